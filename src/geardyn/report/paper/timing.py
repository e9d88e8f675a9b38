"""What the report's dynamic runs would have cost with scipy RK45 (the seed's ode45).

RK45 at rtol 1e-6 is timed at each distinct speed of the runs over a short span started on
the periodic orbit (no transient included), cut into :data:`WINDOWS` equal windows each timed
in CPU time (``time.process_time``: a loaded machine's waiting for a core is not counted), so
that the cost per simulated second comes with its spread over the windows. Each run is booked
with what it simulated (a sensitivity run: one stiffness period of the steady state; a
response run: its record) and the time it took (measured per run).

Three ratios are given, since "how much faster" depends on what is compared:

* **per equal simulated time**: RK45 simulating the same spans as geardyn (``ratio``);
* **per equal result**: RK45 producing the same periodic steady state, which it reaches only
  after integrating the transient out: the span plus the settling time of the slowest mode
  to RK45's rtol, ln(1/rtol)/σ_min (σ_min the smallest modal decay rate of the model);
* **the seed's protocol**: a 10 s record per run (:data:`SEED_RECORD_S`).

At constant speed on the orbit RK45's cost per simulated second is constant up to the
spread measured, so these are estimates, stated as such.
"""

from __future__ import annotations

import math
import time
from collections import defaultdict

import numpy as np

__all__ = ["rk45_costs", "rk45_estimate", "settling_time", "RK45_RTOL", "SEED_RECORD_S", "WINDOWS"]

RK45_RTOL = 1e-6
MIN_SPAN = 5e-3  # s; at least two mesh periods, and at least this long
WINDOWS = 3  # the span is timed in this many windows: the spread of the cost per simulated second
SEED_RECORD_S = 10.0  # s, "each simulation was run for 10 s"


def _speed_key(speed: float) -> float:
    return round(float(speed), 9)


def settling_time(model, rtol: float = RK45_RTOL) -> float:
    """Time for the slowest free mode of ``model`` to decay by ``rtol``, s: ln(1/rtol)/σ_min with
    σ = ω_n(ζ − sqrt(ζ² − 1)) for an overdamped mode and ζ ω_n otherwise.

    Parameters
    ----------
    model
        A :class:`~geardyn.dynamics.GearDynamicsModel` (its ``modal`` frequencies and damping).
    rtol
        The relative size the transient must fall to.
    """
    modes = model.modal
    w = 2 * np.pi * np.asarray(modes.natural_frequencies, dtype=float)
    z = np.asarray(modes.damping_ratios, dtype=float)
    sigma = np.where(z >= 1.0, w * (z - np.sqrt(np.maximum(z * z - 1.0, 0.0))), z * w)
    return float(math.log(1.0 / rtol) / np.min(sigma))


def rk45_costs(model, speeds) -> dict:
    """RK45's CPU time per simulated second at each pinion speed, timed in :data:`WINDOWS`
    windows of a short span on the periodic orbit.

    Parameters
    ----------
    model
        The model the short RK45 runs use (see :func:`rk45_estimate`).
    speeds
        Pinion speeds, rad/s (duplicates are timed once).

    Returns
    -------
    dict
        Speed (rad/s, rounded to 1e-9) → ``rk45_span_s`` (span timed, s), ``rk45_cpu_s``
        (RK45's CPU time over it, s), ``rk45_s_per_simulated_s`` (their ratio),
        ``rk45_s_per_simulated_s_min`` / ``_max`` (over the windows), ``windows`` and
        ``cost_s`` (CPU time of the timing, the orbit run included, s).
    """
    from geardyn.dynamics import simulate

    out = {}
    for speed in sorted({_speed_key(s) for s in speeds}):
        c0 = time.process_time()
        mesh_period = 2 * math.pi / speed / model.n_teeth_pinion
        span = max(2 * mesh_period, MIN_SPAN)
        orbit = simulate(model, speed=speed, duration=span)
        edges = np.linspace(0.0, span, WINDOWS + 1)
        rates, total = [], 0.0
        for a, b in zip(edges[:-1], edges[1:]):
            i = int(np.argmin(np.abs(orbit.time - a)))
            t0 = time.process_time()
            simulate(model, speed=speed, duration=b - a, solver="scipy-rk45", rtol=RK45_RTOL,
                     initial=(orbit.displacement[i], orbit.velocity[i]))
            dt = time.process_time() - t0
            total += dt
            rates.append(dt / (b - a))
        out[speed] = {"rk45_span_s": span, "rk45_cpu_s": total, "rk45_s_per_simulated_s": total / span,
                      "rk45_s_per_simulated_s_min": min(rates), "rk45_s_per_simulated_s_max": max(rates),
                      "windows": WINDOWS, "cost_s": time.process_time() - c0}
    return out


def rk45_estimate(model, runs, costs: dict | None = None, settle: float | None = None) -> dict:
    """Estimated RK45 time of ``runs`` and its ratios to the time geardyn took.

    Parameters
    ----------
    model
        The model the short RK45 runs use (the 50 % pitted classic pair: a full-revolution
        table like the pitted runs); None when every speed is in ``costs`` and ``settle`` is
        given.
    runs
        Sequence of :class:`~geardyn.report.paper.core.RunRecord` (speed rad/s, simulated
        duration s, measured time s).
    costs
        :func:`rk45_costs` already timed (e.g. in a worker process while the parts ran);
        speeds of ``runs`` missing from it are timed here.
    settle
        The settling time (:func:`settling_time`), s; None: computed from ``model``.

    Returns
    -------
    dict
        ``runs``, ``simulated_s``, ``geardyn_s`` (measured, summed over the runs),
        ``rk45_estimated_s`` and ``ratio`` (per equal simulated time, with ``ratio_min`` /
        ``ratio_max`` from the windows' spread), ``settling_s``, ``rk45_equal_result_s`` and
        ``ratio_equal_result``, ``rk45_seed_protocol_s`` and ``ratio_seed_protocol``, and
        per-speed ``speeds`` rows.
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
    if settle is None:
        settle = settling_time(model)
    rows, spent = [], 0.0
    for speed, (sim, measured, count) in sorted(by_speed.items()):
        c = costs[speed]
        spent += c["cost_s"]
        per_s = c["rk45_s_per_simulated_s"]
        # the speeds are keyed to 1e-9 rad/s (~1e-8 rpm): rpm to 1e-6 drops that key's round-off
        # (100.0000000003249 -> 100.0) without hiding a real difference
        rows.append({"rpm": round(speed * 30 / math.pi, 6), "runs": count, "simulated_s": sim, "geardyn_s": measured,
                     "rk45_span_s": c["rk45_span_s"], "rk45_cpu_s": c["rk45_cpu_s"],
                     "rk45_s_per_simulated_s": per_s, "rk45_s_per_simulated_s_min": c["rk45_s_per_simulated_s_min"],
                     "rk45_s_per_simulated_s_max": c["rk45_s_per_simulated_s_max"], "rk45_estimated_s": per_s * sim,
                     "rk45_equal_result_s": per_s * (sim + count * settle),
                     "rk45_seed_protocol_s": per_s * count * SEED_RECORD_S})
    measured = sum(r.wall_time for r in runs)

    def ratio(x):
        return x / measured if measured > 0 else float("nan")

    est = sum(row["rk45_estimated_s"] for row in rows)
    equal = sum(row["rk45_equal_result_s"] for row in rows)
    seed = sum(row["rk45_seed_protocol_s"] for row in rows)
    lo = sum(row["rk45_s_per_simulated_s_min"] * row["simulated_s"] for row in rows)
    hi = sum(row["rk45_s_per_simulated_s_max"] * row["simulated_s"] for row in rows)
    return {"runs": len(runs), "simulated_s": sum(r.duration for r in runs), "geardyn_s": measured,
            "rk45_estimated_s": est, "ratio": ratio(est), "ratio_min": ratio(lo), "ratio_max": ratio(hi),
            "settling_s": settle, "rk45_equal_result_s": equal, "ratio_equal_result": ratio(equal),
            "seed_record_s": SEED_RECORD_S, "rk45_seed_protocol_s": seed, "ratio_seed_protocol": ratio(seed),
            "rk45_rtol": RK45_RTOL, "rk45_windows": WINDOWS, "estimate_cost_s": spent, "speeds": rows}
