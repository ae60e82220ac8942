"""Inertial wrenches in the homogeneous coordinates of the disturbance box (Or & Rimon Sec. I and III-A).

Or & Rimon lump the inertial forces of the moving parts of a quasi-statically moving
mechanism into a neighbourhood W of the gravitational wrench, and describe a wrench by its
homogeneous coordinates (the paper's p = f_x / f_y, q = tau / f_y; ours have the opposite sign,
DESIGN.md). This module makes that literal for a body of point masses m_j at r_j with
accelerations a_j, total mass M, COM c, under gravity g and an external wrench
(p_e M g, 0, q_e M g) at the COM.

Derivation. Newton and Euler about the COM for the point masses, contact forces F_i at x_i::

    sum F_i + (p_e M g, -M g) = sum m_j a_j = M a_c
    sum (x_i - c) x F_i + q_e M g = sum m_j (r_j - c) x a_j          (gravity has no moment about c)

so the contacts balance, at the COM, the *effective* wrench (d'Alembert)::

    f_x = M (p_e g - a_c,x)      f_y = -M (g + a_c,y)      tau = M (q_e g - h),   h = sum (m_j / M) (r_j - c) x a_j

Equilibrium of frictional contacts is invariant under positive scaling of the wrench (the
cones are cones), so the effective wrench is held exactly when the static wrench
(p M g, -M g, q M g) is held, with (f_y < 0, i.e. a_c,y > -g)::

    p = f_x / |f_y| = (p_e g - a_c,x) / (g + a_c,y)        q = tau / |f_y| = (q_e g - h) / (g + a_c,y)

No linearisation: the vertical acceleration of the COM rescales both coordinates
(`homogeneous_coordinates`). A COM robust for the box B (Thm. 2) is then in equilibrium
during the motion whenever (p, q) stays in B for every external (p_e, q_e) of the
external box E (affine in p_e, q_e: its vertices suffice).

Common path acceleration. When every moving mass goes along a straight line with one
common path parameter s(t) (``r_j = r_j0 + s Delta_j``), ``a_j = u Delta_j`` with
``u = s''(t)``, ``a_c = u Delta_c``, and ``h = u eta`` with ``eta = sum (m_j / M)
(r_j0 - c_0) x Delta_j`` *constant along the line* (the s-dependent part is
``s sum m_j (Delta_j - Delta_c) x Delta_j / M = -s Delta_c x Delta_c = 0``). Each box side
is then one linear inequality in u after multiplying by ``g + u Delta_c,y > 0``, so the
accelerations the box allows form an exact interval (`acceleration_interval`).
"""

import math
from dataclasses import dataclass

import numpy as np


def homogeneous_coordinates(masses, positions, accelerations, gravity, external=(0.0, 0.0)):
    """(p, q) of the effective wrench of point masses in motion (module docstring; Or & Rimon Sec. III-A).

    masses : (n,) [kg]; positions, accelerations : (..., n, 2) [m], [m/s^2] (leading axes: instants);
    gravity [m/s^2] > 0; external : (p_e, q_e), the external wrench in weight-relative units ([-], [m]).
    Returns ``(p [-], q [m])``, floats or arrays of the leading shape; raises ValueError when the COM
    accelerates down at g or more (f_y >= 0: the contacts would have to pull).
    """
    m = np.asarray(masses, dtype=float)
    r = np.asarray(positions, dtype=float)
    a = np.asarray(accelerations, dtype=float)
    total = m.sum()
    com = np.einsum("j,...jk->...k", m, r) / total
    a_com = np.einsum("j,...jk->...k", m, a) / total
    arms = r - com[..., None, :]
    h = np.einsum("j,...j->...", m, arms[..., 0] * a[..., 1] - arms[..., 1] * a[..., 0]) / total
    lift = gravity + a_com[..., 1]
    if np.any(lift <= 0):
        worst = float(np.max(-a_com[..., 1]))
        raise ValueError(f"the COM accelerates downwards at {worst:.4g} m/s^2 >= g = {gravity:g}: "
                         f"the contacts cannot push (f_y >= 0)")
    p_e, q_e = external
    p, q = (p_e * gravity - a_com[..., 0]) / lift, (q_e * gravity - h) / lift
    return (float(p), float(q)) if np.ndim(p) == 0 else (p, q)


@dataclass(frozen=True)
class AccelerationInterval:
    """The common path accelerations u [1/s^2] with (p, q) in the box for every external vertex.

    lower <= 0 <= upper when the external box lies in the box; ``binding_lower`` / ``binding_upper`` name
    the side that limits each end ("p_lo", "p_hi", "q_lo", "q_hi", "lift" or None when unbounded).
    """

    lower: float
    upper: float
    binding_lower: str | None
    binding_upper: str | None


def acceleration_interval(delta_com, eta, box_p, box_q, external_vertices, gravity):
    """The exact interval of common path accelerations u for a straight motion (module docstring).

    delta_com : (2,) [m] the COM displacement per unit of path parameter (Delta_c);
    eta : [m^2] ``sum (m_j / M) (r_j0 - c_0) x Delta_j``;
    box_p, box_q : the box B ([lo, hi]); external_vertices : [(p_e, q_e)] of the external box E.
    Each side of B, for each vertex of E, reads ``u * a <= b`` (times ``g + u Delta_c,y > 0``):

        p >= p_lo:  u (p_lo Dc_y + Dc_x) <= (p_e - p_lo) g      p <= p_hi:  -u (p_hi Dc_y + Dc_x) <= (p_hi - p_e) g
        q >= q_lo:  u (q_lo Dc_y + eta)  <= (q_e - q_lo) g      q <= q_hi:  -u (q_hi Dc_y + eta)  <= (q_hi - q_e) g
        lift:       -u Dc_y < g

    Raises ValueError when an external vertex lies outside B (no acceleration at all is allowed).
    """
    dx, dy = float(delta_com[0]), float(delta_com[1])
    lower, upper = -math.inf, math.inf
    binding_lower = binding_upper = None
    sides = []
    for p_e, q_e in external_vertices:
        if not (box_p[0] <= p_e <= box_p[1] and box_q[0] <= q_e <= box_q[1]):
            raise ValueError(f"the external disturbance ({p_e:g}, {q_e:g}) lies outside the box "
                             f"p {list(box_p)}, q {list(box_q)}")
        sides += [("p_lo", box_p[0] * dy + dx, (p_e - box_p[0]) * gravity),
                  ("p_hi", -(box_p[1] * dy + dx), (box_p[1] - p_e) * gravity),
                  ("q_lo", box_q[0] * dy + eta, (q_e - box_q[0]) * gravity),
                  ("q_hi", -(box_q[1] * dy + eta), (box_q[1] - q_e) * gravity)]
    sides.append(("lift", -dy, gravity))
    for name, a, b in sides:
        if a > 0 and b / a < upper:
            upper, binding_upper = b / a, name
        elif a < 0 and b / a > lower:
            lower, binding_lower = b / a, name
    return AccelerationInterval(lower, upper, binding_lower, binding_upper)
