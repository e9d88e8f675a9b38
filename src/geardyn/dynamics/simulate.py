"""``simulate``: one entry point for every solver, returning a :class:`SimulationResult`."""

from __future__ import annotations

import math
import warnings
import time as _time

import numpy as np

from geardyn.dynamics.integrals import average, channels
from geardyn.dynamics.model import GearDynamicsModel
from geardyn.dynamics.results import SimulationResult
from geardyn.dynamics.sampling import check_output_size, model_sampling
from geardyn.dynamics.solvers import resolve_solver
from geardyn.errors import GeardynWarning, ParameterError, SolverError

__all__ = ["simulate"]


def simulate(
    model: GearDynamicsModel,
    *,
    speed: float,
    duration: float,
    solver: str = "auto",
    initial=None,
    fs_factor: float = 10.0,
    min_samples_per_mesh: int = 32,
    samples_per_mesh: int | None = None,
    substeps: int = 1,
    progress: bool = False,
    rtol: float | None = None,
    atol: float | None = None,
    max_steps: float | None = None,
    max_step: float | None = None,
    stiffness_angle: str | None = None,
    **options,
) -> SimulationResult:
    """Simulate the 6-DOF model at a constant pinion speed.

    Parameters
    ----------
    model
        The assembled model.
    speed
        Pinion speed Ω, rad/s (``to_si("1500 rpm", "rad/s")`` at the boundary).
    duration
        Record length, s.
    solver
        ``"auto"`` (:func:`~geardyn.dynamics.solvers.registry.resolve_solver`: steady state
        when ``initial`` is None, else march; ``scipy-radau`` from the static deflection with
        ``stiffness_angle="simulated"``) or a registered name (``"steady"``, ``"march"``,
        ``"scipy-rk45"``, ``"scipy-radau"``, see ``geardyn.dynamics.solvers.SOLVERS``).
    initial
        None (steady state wanted; the time-marching solvers then start from ``"static"``),
        ``"static"``, ``"zero"`` or a pair (q̃0, q̃̇0) of 6-vectors in m/rad, m/s, rad/s.
    fs_factor, min_samples_per_mesh, samples_per_mesh, substeps
        Time-grid rule, see :func:`geardyn.dynamics.sampling.choose_sampling`.
    progress
        A tqdm bar on stderr.
    rtol, atol, max_steps, max_step
        Options of the scipy solvers (see :func:`~geardyn.dynamics.solvers.reference.solve_scipy`).
    stiffness_angle
        ``"nominal"`` (default: k read at the nominal pinion angle Ω t, a linear periodic
        model) or ``"simulated"`` (k at Ω t + θ̃₁(t), nonlinear; scipy solvers only).
    **options
        Further options of the chosen solver (those in its ``SolverSpec.options``, e.g. of a
        solver added through the registry); any other is refused.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ParameterError
        Bad options (unknown solver, an option the solver does not take, bad grid), or a run
        above the size limits of :func:`~geardyn.dynamics.sampling.check_run_size` (2 GiB of
        output arrays, 2e7 integration steps, 1e6 step propagators).
    SolverError
        A solver that cannot give a trustworthy result (a stiff set for RK45, no stable
        steady state, an integration failure).
    """
    if stiffness_angle not in (None, "nominal", "simulated"):
        raise ParameterError(f"stiffness_angle={stiffness_angle!r} must be 'nominal' or 'simulated'")
    spec = resolve_solver(solver, initial=initial, stiffness_angle=stiffness_angle)
    name = spec.name
    extra = {k: v for k, v in (("rtol", rtol), ("atol", atol), ("max_steps", max_steps),
                                              ("max_step", max_step), ("stiffness_angle", stiffness_angle))
             if v is not None}
    extra.update(options)
    if stiffness_angle == "nominal":
        extra.pop("stiffness_angle")  # every solver reads k at the nominal angle
    elif stiffness_angle == "simulated" and not spec.nonlinear:
        from geardyn.dynamics.solvers import SOLVERS

        able = ", ".join(s.name for s in SOLVERS.values() if s.nonlinear)
        raise ParameterError(
            f"stiffness_angle='simulated' makes the model nonlinear: solver {name!r} cannot take it; "
            f"use {able}"
        )
    if initial is not None and not spec.takes_initial:
        raise SolverError(f"solver {name!r} computes the periodic steady state; it takes no initial state "
                          "(use solver 'march' for a transient)")
    bad = sorted(set(extra) - spec.options)
    if bad:
        raise ParameterError(f"solver {name!r} does not take option(s) {', '.join(bad)}")
    if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0):
        raise ParameterError(f"speed={speed!r} rad/s must be finite and > 0")
    sampling = model_sampling(model, speed=float(speed), duration=float(duration), fs_factor=fs_factor,
                              min_samples_per_mesh=min_samples_per_mesh, samples_per_mesh=samples_per_mesh,
                              substeps=substeps)
    check_output_size(sampling)  # before any large array or long loop
    if spec.check_size is not None:
        spec.check_size(sampling)
    run_initial = initial
    if spec.takes_initial and initial is None:
        run_initial = "static"
    t0 = _time.perf_counter()
    q, qd, info = spec.solve(model, sampling, initial=run_initial, progress=progress, **extra)
    info.pop("periodic", None)
    sums = info.pop("sums", None)
    periodic = spec.periodic
    time = np.arange(q.shape[0]) / sampling.fs
    angle = speed * time
    if stiffness_angle == "simulated":
        angle = model.simulated_angle(angle, q[:, 2])  # θ̃₁ less its static part
    ch = channels(model, angle, q, qd)
    acc, dte, force, k = ch["qdd"], ch["dte"], ch["mesh_force"], ch["mesh_stiffness"]
    contact = info.pop("contact", None)  # a backlash solver (solvers/backlash.py): its contact law
    if contact is not None:
        force = contact.force(dte, qd @ model.mesh_vector, angle)
        acc = (model.forcing - qd @ model.structural_damping - q @ model.structural_stiffness
               - np.outer(force, model.mesh_vector)) / np.diag(model.mass_matrix)
        sums = None  # the Simpson sums of the linear law do not apply
    elif force.size and float(np.min(force)) < 0.0:
        warnings.warn(
            f"the mesh force turns negative (min {float(np.min(force)):.4g} N): the teeth would separate, "
            "which this linear model does not represent (contact loss is not modelled)",
            GeardynWarning,
            stacklevel=2,
        )
    n = sampling.n_samples
    if periodic:  # one period of a steady state: the record repeats it exactly
        q, qd, acc, dte, force, k = (_tile(x, n) for x in (q, qd, acc, dte, force, k))
        time = np.arange(n) / sampling.fs
    # time averages integrated over every step (Simpson per step, docs/dynamics.md), from
    # solvers that provide them (not the scipy references, nor k at the simulated angle)
    averages = average(sums) if sums and stiffness_angle != "simulated" else {}
    wall = _time.perf_counter() - t0
    run_options = {
        "speed": float(speed), "duration": float(duration), "solver": name,
        "initial": _json_initial(initial), "fs_factor": float(fs_factor),
        "min_samples_per_mesh": int(min_samples_per_mesh), "samples_per_mesh": samples_per_mesh,
        "substeps": int(substeps),
        **{key: (v.tolist() if isinstance(v, np.ndarray) else v) for key, v in extra.items()},  # JSON-able
    }
    return SimulationResult(
        time=time, displacement=q, velocity=qd, acceleration=acc, dte=dte, mesh_force=force,
        mesh_stiffness=k, model=model, sampling=sampling, solver=name, options=run_options, info=info,
        wall_time=wall, averages=averages,
    )


def _tile(period: np.ndarray, n: int) -> np.ndarray:
    """The first n rows of ``period`` repeated cyclically (as ``np.resize``, ~3x faster)."""
    m = period.shape[0]
    out = np.empty((n,) + period.shape[1:])
    whole = n // m
    out[:whole * m].reshape((whole,) + period.shape)[:] = period
    out[whole * m:] = period[:n - whole * m]
    return out


def _json_initial(initial):
    if initial is None or isinstance(initial, str):
        return initial
    q0, qd0 = initial
    return [np.asarray(q0, dtype=float).tolist(), np.asarray(qd0, dtype=float).tolist()]
