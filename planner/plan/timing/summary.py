"""What a timed trajectory asks of the robot and leaves for the world: peak speeds and accelerations, the reserve.

The *reserve* at an instant is the largest outside push the box still holds on top of the robot's own inertial
wrench, in the box's units: with the inertial part (p, q) = ((-a_cx) / W', (-h) / W') (``W' = g + a_cy``,
`models.inertial`), an external (p_e, q_e) adds ``p_e g / W'`` and ``q_e g / W'``, so the box holds every
``|p_e| <= min(p_hi - p, p - p_lo) W' / g`` (and likewise q). The timing keeps the inertial part inside the box
minus ``[disturbance] external_p, external_q``, so the reserve is at least that external part.
"""

import numpy as np

from models.inertial import homogeneous_coordinates

from planner.plan.timing.durations import masses_of


def motion_summary(scenario, times, positions, velocity, acceleration):
    """``{"peaks": {...}, "reserve": {...}}`` of samples at ``times`` (n,) with every body's ``positions``,
    ``velocity`` and ``acceleration`` (n, bodies, 2): the largest base and pad speeds [m/s] and accelerations
    [m/s^2], and the least reserve in p [-] and q [m] with the time [s] it occurs at (module docstring)."""
    masses = masses_of(scenario.robot)
    speed = np.hypot(velocity[..., 0], velocity[..., 1])
    accel = np.hypot(acceleration[..., 0], acceleration[..., 1])
    p, q = homogeneous_coordinates(masses, positions, acceleration, scenario.gravity)
    lift = 1.0 + np.einsum("j,nj->n", masses, acceleration[..., 1]) / masses.sum() / scenario.gravity
    box = scenario.disturbance
    room_p = np.minimum(box.p[1] - p, p - box.p[0]) * lift
    room_q = np.minimum(box.q[1] - q, q - box.q[0]) * lift
    i, j = int(np.argmin(room_p)), int(np.argmin(room_q))
    return {"peaks": {"base_speed": float(speed[:, 0].max()), "base_acceleration": float(accel[:, 0].max()),
                      "pad_speed": float(speed[:, 1:].max()), "pad_acceleration": float(accel[:, 1:].max())},
            "reserve": {"p": float(room_p[i]), "t_p": float(times[i]), "q": float(room_q[j]), "t_q": float(times[j])}}


def motion_text(timing):
    """One line of a timed plan's peaks and reserve (``timing["peaks"]``, ``timing["reserve"]``, as
    `motion_summary` makes them), and the inertial budget its motion takes when less than the whole one
    (``timing["inertial_budget"]``), for the summary and the viewer; None for a timing without them (older plans)."""
    peaks, reserve = timing.get("peaks"), timing.get("reserve")
    if peaks is None:
        return None
    budget = timing.get("inertial_budget")
    taken = "" if budget is None else (
        f"; the motion takes the inertial budget p [{budget['p'][0]:.3g}, {budget['p'][1]:.3g}], q "
        f"[{budget['q'][0]:.3g}, {budget['q'][1]:.3g}] m (timing.inertial_budget), less than the box leaves it")
    return (f"peaks: base {peaks['base_speed']:.3g} m/s, {peaks['base_acceleration']:.3g} m/s^2; swinging pad "
            f"{peaks['pad_speed']:.3g} m/s, {peaks['pad_acceleration']:.3g} m/s^2; reserve for outside pushes at the "
            f"worst instant: p {reserve['p']:.3g} (t = {reserve['t_p']:.3g} s), q {reserve['q']:.3g} m "
            f"(t = {reserve['t_q']:.3g} s){taken}")
