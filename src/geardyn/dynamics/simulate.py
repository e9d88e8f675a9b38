"""``simulate``: one entry point for every solver, returning a :class:`SimulationResult`."""

from __future__ import annotations

import math
import warnings
import time as _time

import numpy as np

from geardyn.dynamics.model import GearDynamicsModel
from geardyn.dynamics.results import SimulationResult
from geardyn.dynamics.sampling import check_output_size, choose_sampling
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
    modal = model.modal
    sampling = choose_sampling(
        speed=float(speed), duration=float(duration), n_teeth_pinion=model.n_teeth_pinion,
        table_samples_per_mesh=model.samples_per_mesh, n_mesh_cycles=model.n_mesh_cycles,
        max_natural_frequency=float(modal.natural_frequencies[-1]), fs_factor=fs_factor,
        min_samples_per_mesh=min_samples_per_mesh, samples_per_mesh=samples_per_mesh, substeps=substeps,
    )
    check_output_size(sampling)  # before any large array or long loop
    if spec.check_size is not None:
        spec.check_size(sampling)
    run_initial = initial
    if spec.takes_initial and initial is None:
        run_initial = "static"
    t0 = _time.perf_counter()
    q, qd, info = spec.solve(model, sampling, initial=run_initial, progress=progress, **extra)
    info.pop("periodic", None)
    periodic = spec.periodic
    time = np.arange(q.shape[0]) / sampling.fs
    angle = speed * time
    if stiffness_angle == "simulated":
        angle = model.simulated_angle(angle, q[:, 2])  # θ̃₁ less its static part
    k = model.mesh_stiffness_at(angle)
    c = model.mesh_damping_at(k)
    p = model.mesh_vector
    dte, dte_dot = q @ p, qd @ p
    force = k * dte + c * dte_dot
    if force.size and float(np.min(force)) < 0.0:
        warnings.warn(
            f"the mesh force turns negative (min {float(np.min(force)):.4g} N): the teeth would separate, "
            "which this linear model does not represent (contact loss is not modelled)",
            GeardynWarning,
            stacklevel=2,
        )
    # M q̈ = f − C_s q̇ − K_s q − p F   (exact, with the same k(t) the solvers used)
    acc = (model.forcing - qd @ model.structural_damping - q @ model.structural_stiffness
           - np.outer(force, p)) / np.diag(model.mass_matrix)
    n = sampling.n_samples
    if periodic:  # one period of a steady state: the record repeats it exactly
        q, qd, acc = (np.resize(x, (n, 6)) for x in (q, qd, acc))  # np.resize repeats cyclically
        dte, force, k = (np.resize(x, n) for x in (dte, force, k))
        time = np.arange(n) / sampling.fs
    wall = _time.perf_counter() - t0
    run_options = {
        "speed": float(speed), "duration": float(duration), "solver": name,
        "initial": _json_initial(initial), "fs_factor": float(fs_factor),
        "min_samples_per_mesh": int(min_samples_per_mesh), "samples_per_mesh": samples_per_mesh,
        "substeps": int(substeps), **extra,
    }
    return SimulationResult(
        time=time, displacement=q, velocity=qd, acceleration=acc, dte=dte, mesh_force=force,
        mesh_stiffness=k, model=model, sampling=sampling, solver=name, options=run_options, info=info,
        wall_time=wall,
    )


def _json_initial(initial):
    if initial is None or isinstance(initial, str):
        return initial
    q0, qd0 = initial
    return [np.asarray(q0, dtype=float).tolist(), np.asarray(qd0, dtype=float).tolist()]
