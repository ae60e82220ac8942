"""Exact geometry of the corner blends of a trajectory that does not stop at a knot.

A timed plan may pass an interior knot ``K`` of a rest-to-rest run without stopping: near ``K`` every body
leaves its straight path at ``A = K + beta (K_prev - K)`` and rejoins the next one at ``B = K + beta (K_next - K)``
on the quadratic Bezier curve with control point ``K`` (`bezier`), all bodies at one common parameter. Each
body's blend lies in its triangle ``(A, K, B)``, and every point a leg occupies lies in the convex hull of its
base's and its pad's triangles. So a blend is safe when those polygons are (no sampling):

`triangle_clearances`
    the slack of each point's triangle against the terrain at a clearance c > 0: the least exact clearance of its
    three edges (`models.motion_geometry.path_clearances`, every edge in one evaluation). The terrain is a
    connected polyline running past the triangle, so a triangle whose edges all keep c > 0 from it has no terrain
    inside either.
`polygon_enters_terrain`, `polygons_enter_terrain`
    whether any terrain segment enters the open interior of a convex polygon (the hull of a leg's triangles);
    a hull that stays out of the terrain and holds the base, which is above it, is above it all. The foothold
    of a loaded leg is a vertex of its hull and may touch its segment.
`triangle_distance`
    the distance of the origin to a triangle (the pad-minus-base triangle of a leg: the inner reach); the outer
    reach holds on the whole triangle when it holds at its vertices (the norm is convex).

This module owns no physics and never imports ``planner`` or ``viz``.
"""

import numpy as np

from .motion_geometry import path_clearances

__all__ = ["bezier", "convex_hull", "polygon_enters_terrain", "polygons_enter_terrain", "triangle_clearances",
           "triangle_distance"]

INSIDE = 1e-9    # [m] a terrain point must be this far inside the polygon to count as entering it


def bezier(a, k, b, tau):
    """Points, first and second derivatives (in tau) of the quadratic Bezier curve A -> B with control point K.

    ``a``, ``k``, ``b``: arrays of one shape (any leading axes, e.g. (bodies, 2)); ``tau``: (n,) in [0, 1].
    Returns three arrays of shape (n, *shape).
    """
    a, k, b = (np.asarray(v, dtype=float) for v in (a, k, b))
    tau = np.asarray(tau, dtype=float).reshape((-1,) + (1,) * a.ndim)
    point = (1 - tau) ** 2 * a + 2 * tau * (1 - tau) * k + tau ** 2 * b
    first = 2 * (1 - tau) * (k - a) + 2 * tau * (b - k)
    second = np.broadcast_to(2 * (a - 2 * k + b), point.shape)
    return point, first, second


def triangle_clearances(terrain, triangles):
    """[m] for each ``(triangle, clearance)`` of ``triangles``: the least (signed distance - clearance) over the
    triangle ``(A, K, B)`` (3, 2), its edges' exact minimum; every edge of every triangle in one evaluation.

    ``clearance`` > 0 [m] (see the module docstring for why the edges decide the triangle)."""
    edges = []
    for triangle, clearance in triangles:
        corners = np.asarray(triangle, dtype=float)
        edges += [(corners[i], corners[(i + 1) % 3], clearance, clearance) for i in range(3)]
    slacks = [result.slack for result in path_clearances(terrain, edges)] if edges else []
    return [min(slacks[3 * j:3 * j + 3]) for j in range(len(triangles))]


def convex_hull(points):
    """The convex hull of ``points`` (n, 2), counter-clockwise, without repeated or collinear vertices (monotone
    chain); fewer than 3 vertices for degenerate input."""
    pts = sorted(set(map(tuple, np.asarray(points, dtype=float).tolist())))
    if len(pts) <= 2:
        return np.array(pts, dtype=float).reshape(-1, 2)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def polygon_enters_terrain(terrain, polygon, inside=INSIDE):
    """Whether some terrain segment enters the open convex ``polygon`` (counter-clockwise, `convex_hull`) by more
    than ``inside`` [m]; a polygon of fewer than 3 vertices (a point, a segment) has no interior to enter.

    Each terrain segment is clipped against the polygon's edges moved inwards by ``inside`` (Cyrus-Beck): it
    enters when a part of it remains.
    """
    return bool(polygons_enter_terrain(terrain, [polygon], inside)[0])


def polygons_enter_terrain(terrain, polygons, inside=INSIDE):
    """(n,) `polygon_enters_terrain` of each of ``polygons``, CHUNK polygons at a time against the terrain
    segments that meet their common bounding box (no other segment can enter them). A chunk's polygons are
    padded to its most edges with edges that hold everywhere (normal 0, limit +inf)."""
    vertices = np.asarray(terrain.vertices, dtype=float)
    starts, ends = vertices[:-1], vertices[1:]
    low, high = np.minimum(starts, ends), np.maximum(starts, ends)
    out = np.zeros(len(polygons), dtype=bool)
    shapes = [np.asarray(polygon, dtype=float).reshape(-1, 2) for polygon in polygons]
    solid = [i for i, polygon in enumerate(shapes) if len(polygon) >= 3]
    for chunk in (solid[i:i + CHUNK] for i in range(0, len(solid), CHUNK)):
        width = max(len(shapes[i]) for i in chunk)
        normals = np.zeros((len(chunk), width, 2))
        limits = np.full((len(chunk), width), np.inf)                             # inside: n . x <= limit
        for row, i in enumerate(chunk):
            polygon = shapes[i]
            edges = np.roll(polygon, -1, axis=0) - polygon
            outward = np.column_stack([edges[:, 1], -edges[:, 0]])                 # outward for ccw
            outward /= np.hypot(outward[:, 0], outward[:, 1])[:, None]
            normals[row, :len(polygon)] = outward
            limits[row, :len(polygon)] = np.einsum("kj,kj->k", outward, polygon) - inside
        corners = np.concatenate([shapes[i] for i in chunk])
        near = np.flatnonzero(np.all(low <= corners.max(axis=0), axis=1) & np.all(high >= corners.min(axis=0), axis=1))
        if not len(near):
            continue
        rate = np.einsum("sj,pej->pse", ends[near] - starts[near], normals)          # (polygons, segments, edges)
        at0 = np.einsum("sj,pej->pse", starts[near], normals)
        bound = limits[:, None, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (bound - at0) / rate
        hi = np.min(np.where(rate > 0.0, t, 1.0), axis=2, initial=1.0)
        lo = np.max(np.where(rate < 0.0, t, 0.0), axis=2, initial=0.0)
        outside = np.any((rate == 0.0) & (at0 > bound), axis=2)                    # parallel to an edge, beyond it
        out[chunk] = np.any((lo < hi) & ~outside, axis=1)
    return out


CHUNK = 64    # polygons decided together by `polygons_enter_terrain` (bounds its arrays)


def triangle_distance(triangle):
    """[m] the distance from the origin to the triangle ``(A, K, B)`` (3, 2): 0 when it contains the origin."""
    t = np.asarray(triangle, dtype=float)
    signs = [t[i, 0] * t[(i + 1) % 3, 1] - t[i, 1] * t[(i + 1) % 3, 0] for i in range(3)]
    if all(s >= 0 for s in signs) or all(s <= 0 for s in signs):
        return 0.0
    distances = []
    for i in range(3):
        a, b = t[i], t[(i + 1) % 3]
        d = b - a
        length = float(d @ d)
        along = 0.0 if length == 0.0 else float(np.clip(-(a @ d) / length, 0.0, 1.0))
        distances.append(float(np.hypot(*(a + along * d))))
    return min(distances)
