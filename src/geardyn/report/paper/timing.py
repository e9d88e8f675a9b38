"""What the report's dynamic runs would have cost with scipy RK45 (the seed's ode45).

RK45 at rtol 1e-6 is timed over a short span at each distinct speed of the runs, started on
the periodic orbit (so no transient is included), and its cost per simulated second is
applied to the runs' total simulated time at that speed. At constant speed on the orbit
the cost per simulated second is constant, so this is an estimate, stated as such.
"""

from __future__ import annotations

import math
import time
from collections import defaultdict

__all__ = ["rk45_costs", "rk45_estimate", "RK45_RTOL"]

RK45_RTOL = 1e-6
MIN_SPAN = 5e-3  # s; at least two mesh periods, and at least this long


def _speed_key(speed: float) -> float:
    return round(float(speed), 9)


def rk45_costs(model, speeds) -> dict:
    """RK45's wall time per simulated second at each pinion speed, timed on a short span.

    Parameters
    ----------
    model
        The model the short RK45 runs use (see :func:`rk45_estimate`).
    speeds
        Pinion speeds, rad/s (duplicates are timed once).

    Returns
    -------
    dict
        Speed (rad/s, rounded to 1e-9) → ``rk45_span_s`` (span timed, s), ``rk45_wall_s``
        (RK45's wall time over it, s), ``rk45_s_per_simulated_s`` and ``cost_s`` (the wall
        time of the timing, the orbit run included, s).
    """
    from geardyn.dynamics import simulate

    out = {}
    for speed in sorted({_speed_key(s) for s in speeds}):
        mesh_period = 2 * math.pi / speed / model.n_teeth_pinion
        span = max(2 * mesh_period, MIN_SPAN)
        orbit = simulate(model, speed=speed, duration=span)
        t0 = time.perf_counter()
        simulate(model, speed=speed, duration=span, solver="scipy-rk45", rtol=RK45_RTOL,
                 initial=(orbit.displacement[0], orbit.velocity[0]))
        t_ref = time.perf_counter() - t0
        out[speed] = {"rk45_span_s": span, "rk45_wall_s": t_ref, "rk45_s_per_simulated_s": t_ref / span,
                      "cost_s": t_ref + orbit.wall_time}
    return out


def rk45_estimate(model, runs, costs: dict | None = None) -> dict:
    """Estimated RK45 wall time of ``runs`` and the ratio to the time geardyn took.

    Parameters
    ----------
    model
        The model the short RK45 runs use (the 50 % pitted classic pair: a full-revolution
        table like the pitted runs; the healthy runs' cost per second is the same to within
        the kinks of k(t)).
    runs
        Sequence of :class:`~geardyn.report.paper.core.RunRecord` (speed rad/s, duration s,
        wall time s).
    costs
        :func:`rk45_costs` already timed (e.g. in a worker process while the parts ran);
        speeds of ``runs`` missing from it are timed here.

    Returns
    -------
    dict
        ``runs``, ``simulated_s``, ``geardyn_wall_s``, ``rk45_estimated_s``, ``ratio`` and
        per-speed ``speeds`` rows (``rpm``, ``simulated_s``, ``rk45_span_s``,
        ``rk45_wall_s``, ``rk45_s_per_simulated_s``).
    """
    by_speed = defaultdict(lambda: [0.0, 0.0, 0])
    for r in runs:
        acc = by_speed[_speed_key(r.speed)]
        acc[0] += r.duration
        acc[1] += r.wall_time
        acc[2] += 1
    costs = dict(costs or {})
    missing = [s for s in by_speed if s not in costs]
    if missing:
        costs.update(rk45_costs(model, missing))
    rows, total_est, t_spent = [], 0.0, 0.0
    for speed, (sim, wall, count) in sorted(by_speed.items()):
        c = costs[speed]
        t_spent += c["cost_s"]
        per_s = c["rk45_s_per_simulated_s"]
        total_est += per_s * sim
        # the speeds are keyed to 1e-9 rad/s (~1e-8 rpm): rpm to 1e-6 drops that key's round-off
        # (100.0000000003249 -> 100.0) without hiding a real difference
        rows.append({"rpm": round(speed * 30 / math.pi, 6), "runs": count, "simulated_s": sim, "geardyn_wall_s": wall,
                     "rk45_span_s": c["rk45_span_s"], "rk45_wall_s": c["rk45_wall_s"],
                     "rk45_s_per_simulated_s": per_s, "rk45_estimated_s": per_s * sim})
    wall = sum(r.wall_time for r in runs)
    return {"runs": len(runs), "simulated_s": sum(r.duration for r in runs), "geardyn_wall_s": wall,
            "rk45_estimated_s": total_est, "ratio": (total_est / wall) if wall > 0 else float("nan"),
            "rk45_rtol": RK45_RTOL, "estimate_cost_s": t_spent, "speeds": rows}
