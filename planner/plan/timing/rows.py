"""The constraints of a fly-through timing, as rows ``alpha u + beta x <= gamma`` at points of a run's path.

At a point of the path (`planner.plan.timing.path.Run.evaluate`: every body's X, X', X'' in s) the body accelerations
are
``a_j = X_j' u + X_j'' x`` (u = s'', x = s'^2): linear in (u, x). So are, times ``W = g + a_cy > 0``, the box's
homogeneous coordinates of gravity plus the inertial wrench plus an external one (`models.inertial`):

    p W = p_e g - a_cx,      q W = q_e g - h,      h = sum_j (m_j / M) (X_j - c) x a_j

Rows (families of `FAMILIES`):

- ``inertial budget``: for every corner (p_e, q_e) of the box's external part, p and q inside the box shrunk by
  GRID_MARGIN of the inertial budget's half-widths (the rows hold at the grid's points; the margin covers the
  motion between them, which `climb verify` checks at every sample);
- ``lift``: ``W >= LIFT g``: the contacts keep pushing;
- ``timing.max_*_speed``: ``|X_j'|^2 x <= ((1 - SPEED_MARGIN) v)^2`` for the base and every moving pad;
- ``timing.max_*_acceleration``: the acceleration inside the regular octagon inscribed in the circle of radius a
  (8 half-planes, inside the true limit).

Bounded sliding needs no row: the NLP makes the swing stances' cone hold for every wrench of the inertial budget
(`planner.nlp.constraints.sliding`), which the inertial-budget rows keep the motion in.
"""

import math
from dataclasses import dataclass

import numpy as np

from planner.plan.timing.durations import external_vertices, masses_of
from planner.plan.timing.topp import Rows

GRID_MARGIN = 0.02     # [-] of the inertial budget's half-width, kept at the grid's points
SPEED_MARGIN = 0.01    # [-] of a speed limit, kept at the grid's points
LIFT = 0.1             # [-] of g: the least vertical push of the contacts
OCTAGON = [(math.cos(k * math.pi / 4), math.sin(k * math.pi / 4)) for k in range(8)]
FAMILIES = ("inertial budget (p_lo)", "inertial budget (p_hi)", "inertial budget (q_lo)", "inertial budget (q_hi)",
            "lift", "timing.max_base_speed", "timing.max_pad_speed", "timing.max_base_acceleration",
            "timing.max_pad_acceleration")


@dataclass(frozen=True)
class RowBounds:
    """What the rows need of a scenario, read from it once (`row_bounds`) for every point of every run."""
    masses: np.ndarray      # (bodies,) [kg] `masses_of`
    gravity: float          # [m/s^2]
    box: tuple              # (p_lo, p_hi, q_lo, q_hi): the box shrunk by GRID_MARGIN of the budget's half-widths
    external: tuple         # ((p_e, q_e), ...) the corners of the box's external part
    base: tuple             # (max speed, max acceleration) of the base
    pad: tuple              # (max speed, max acceleration) of a swinging pad


def row_bounds(scenario):
    """The `RowBounds` of ``scenario``."""
    box, budget, timing = scenario.disturbance, scenario.inertial_budget, scenario.timing
    margin_p = GRID_MARGIN * 0.5 * (budget.p[1] - budget.p[0])
    margin_q = GRID_MARGIN * 0.5 * (budget.q[1] - budget.q[0])
    return RowBounds(masses=masses_of(scenario.robot), gravity=scenario.gravity,
                     box=(box.p[0] + margin_p, box.p[1] - margin_p, box.q[0] + margin_q, box.q[1] - margin_q),
                     external=tuple(external_vertices(scenario)),
                     base=(timing.max_base_speed, timing.max_base_acceleration),
                     pad=(timing.max_pad_speed, timing.max_pad_acceleration))


def point_rows(bounds, points, first, second, moving):
    """``(alpha, beta, gamma, family)`` of the rows at path points: arrays (m, R) and the family index (R,) of each
    row into `FAMILIES`. ``bounds``: the scenario's `RowBounds`; ``points``, ``first``, ``second``: (m, bodies, 2),
    the X, X', X'' of `Run.evaluate`; ``moving``: (bodies,) the bodies whose speed and acceleration limits apply
    (those that move in the run)."""
    masses = bounds.masses
    total = masses.sum()
    g = bounds.gravity
    c = np.einsum("j,njk->nk", masses, points) / total
    dc, ddc = (np.einsum("j,njk->nk", masses, d) / total for d in (first, second))
    arms = points - c[:, None, :]
    cross = lambda a, b: a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]          # noqa: E731
    h_u, h_x = (np.einsum("j,nj->n", masses, cross(arms, d)) / total for d in (first, second))
    p_lo, p_hi, q_lo, q_hi = bounds.box
    rows = []   # (alpha, beta, gamma, family)
    for p_e, q_e in bounds.external:
        rows += [(p_lo * dc[:, 1] + dc[:, 0], p_lo * ddc[:, 1] + ddc[:, 0], np.full(len(c), (p_e - p_lo) * g), 0),
                 (-dc[:, 0] - p_hi * dc[:, 1], -ddc[:, 0] - p_hi * ddc[:, 1], np.full(len(c), (p_hi - p_e) * g), 1),
                 (q_lo * dc[:, 1] + h_u, q_lo * ddc[:, 1] + h_x, np.full(len(c), (q_e - q_lo) * g), 2),
                 (-h_u - q_hi * dc[:, 1], -h_x - q_hi * ddc[:, 1], np.full(len(c), (q_hi - q_e) * g), 3)]
    rows.append((-dc[:, 1], -ddc[:, 1], np.full(len(c), (1.0 - LIFT) * g), 4))
    for body, (speed, acceleration, families) in enumerate(
            [(*bounds.base, (5, 7))] + [(*bounds.pad, (6, 8))] * (points.shape[1] - 1)):
        if not moving[body]:
            continue
        if math.isfinite(speed):
            rows.append((np.zeros(len(c)), np.sum(first[:, body] ** 2, axis=1),
                         np.full(len(c), ((1 - SPEED_MARGIN) * speed) ** 2), families[0]))
        if math.isfinite(acceleration):
            for dx, dy in OCTAGON:
                rows.append((dx * first[:, body, 0] + dy * first[:, body, 1],
                             dx * second[:, body, 0] + dy * second[:, body, 1],
                             np.full(len(c), acceleration * math.cos(math.pi / 8)), families[1]))
    alpha, beta, gamma, family = zip(*rows)
    return np.stack(alpha, axis=1), np.stack(beta, axis=1), np.stack(gamma, axis=1), np.array(family)


def run_rows(bounds, run, grid):
    """`planner.plan.timing.topp.Rows` of every cell of ``grid`` along ``run`` (``bounds``: the scenario's
    `RowBounds`), and the family of each row."""
    moving = np.abs(np.diff(run.knots, axis=0)).max(axis=(0, 2)) > 0
    left = run.evaluate(grid[:-1], side=1)
    right = run.evaluate(grid[1:], side=-1)
    a0, b0, g0, family = point_rows(bounds, *left, moving)
    a1, b1, g1, _ = point_rows(bounds, *right, moving)
    return Rows(alpha=np.stack([a0, a1], axis=1), beta=np.stack([b0, b1], axis=1),
                gamma=np.stack([g0, g1], axis=1)), family
