"""Run-ups and coast-downs of the (backlash) model on a speed profile.

The nominal rotation follows the profile: q = φ(t) v + q̃ with φ = ∫Ω dt
(:class:`~geardyn.dynamics.nonlinear.speed_profile.SpeedProfile`), and k (both flanks) is
read at the integrated nominal angle φ(t). Accelerating the drive line takes the torque
J_eq Ω̇ (J_eq = vᵀMv referred to the pinion), which the motor supplies on top of T_m: its
share that the downstream inertias need passes through the mesh and loads it, and the
rigid deviation stays zero (vᵀ(ΔT e_m − Ω̇ M v) = 0). In the reduced, scaled state this adds
the forcing ΔT(t) Tᵀe_m to the augmented column.

No two steps have the same coefficients, so each step's Magnus-4 exponential is computed in
the compiled loop of the constant-speed fast path (``precomputed=False``), with the same
switch location. The output rate is fixed by the profile's highest speed (the rule of
:func:`~geardyn.dynamics.sampling.choose_sampling`); the table's nodes no longer fall on the
step boundaries, so a step that holds one is accurate to second order only (k has a kink
there). Measured on a rattling run-up against the event reference (tests/test_nonlinear.py):
5.2e-4 of the DTE range at 1 substep, 2.8e-4 at 2, 3.3e-5 at 4, 1.4e-5 at 8 (the constant-speed
fast path, on the node grid, reaches 1e-8 where this needs 8 substeps for 1e-5).

The record carries a once-per-revolution tachometer channel (a pulse in the sample where φ
passes each multiple of 2π) for order tracking.
"""

from __future__ import annotations

import time as _time

import numpy as np

from geardyn.checks import check_number
from geardyn.dynamics.nonlinear.mesh_force import COAST, DRIVE, ContactModel
from geardyn.dynamics.nonlinear.piecewise import PiecewiseSystem
from geardyn.dynamics.nonlinear.reference import initial_contact_state
from geardyn.dynamics.nonlinear.run import NonlinearResult, _result
from geardyn.dynamics.nonlinear.speed_profile import SpeedProfile
from geardyn.dynamics.sampling import check_run_size, model_sampling
from geardyn.dynamics.solvers._system import _GAUSS, initial_state
from geardyn.dynamics.solvers.exponential import _Progress
from geardyn.errors import ParameterError, SolverError

__all__ = ["motor_torque_rate", "simulate_runup"]

_CHUNK_SAMPLES = 1 << 13
MOTOR = 4  # index of θm in q


def motor_torque_rate(model) -> float:
    """J_eq = vᵀMv, the drive line's inertia referred to the pinion, kg m²: the extra motor
    torque is J_eq Ω̇.

    Parameters
    ----------
    model
        The 6-DOF model.
    """
    v = model.rigid_mode
    return float(v @ model.mass_matrix @ v)


def simulate_runup(contact: ContactModel, profile: SpeedProfile, *, fs_factor: float = 10.0,
                   min_samples_per_mesh: int = 32, substeps: int = 1, initial="static", progress: bool = False,
                   switch_tol: float = 1e-10) -> NonlinearResult:
    """Simulate a run-up or coast-down (module docstring).

    Parameters
    ----------
    contact
        The (backlash) model; for the linear model use ``ContactModel(model, 0.0)``, whose
        coast flanks are the drive table, so that F = k δ + c δ̇ for either sign.
    profile
        The speed profile; the record spans its duration.
    fs_factor, min_samples_per_mesh, substeps
        Time-grid rule at the profile's highest speed.
    initial
        ``"static"``, ``"zero"`` or a pair (q̃0, q̃̇0) of 6-vectors (m/rad, m/s and rad/s).
    progress
        A tqdm bar on stderr.
    switch_tol
        Switch instants bracketed to this fraction of a step.

    Returns
    -------
    NonlinearResult
        With ``nominal_angle`` φ(t), ``tacho`` and the profile in ``options``.

    Raises
    ------
    ParameterError
        Not a ContactModel or a SpeedProfile, a grid option that is not a positive number
        (an integer >= 1 for the counts), or a run above the size limits.
    SolverError
        Non-finite states.
    """
    from geardyn.dynamics.nonlinear._kernels import piecewise_chunk

    if not isinstance(contact, ContactModel):
        raise ParameterError(f"contact={type(contact).__name__} must be a ContactModel")
    if not isinstance(profile, SpeedProfile):
        raise ParameterError(f"profile={type(profile).__name__} must be a SpeedProfile")
    check_number("fs_factor", fs_factor, bound="positive")
    check_number("switch_tol", switch_tol, bound="positive")
    for name, value in (("min_samples_per_mesh", min_samples_per_mesh), ("substeps", substeps)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ParameterError(f"{name}={value!r} must be an integer >= 1")
    model = contact.model
    sampling = model_sampling(model, speed=profile.max_speed, duration=profile.duration, fs_factor=fs_factor,
                              min_samples_per_mesh=min_samples_per_mesh, substeps=substeps)
    check_run_size(sampling, "march")
    system = PiecewiseSystem(contact, sampling)
    drive, coast = system.drive, system.coast
    a_s, a_k, a_c = drive.parts
    ak = np.zeros((3, 11, 11))
    ak[DRIVE], ak[COAST] = a_k, coast.parts[1]
    e_m = np.zeros(6)
    e_m[MOTOR] = 1.0
    a_f = np.zeros((11, 11))
    a_f[5:10, 10] = drive.mass_inv @ (drive.basis.T @ e_m) / drive.omega0
    j_eq = motor_torque_rate(model)
    pr, w0 = np.ascontiguousarray(drive.mesh_vector), float(drive.omega0)
    h, sps, n = sampling.step, sampling.steps_per_sample, sampling.n_samples
    q0, qd0 = initial_state(model, initial)
    a, ad, x = drive.split(q0, qd0)
    state = initial_contact_state(float(model.mesh_vector @ q0), float(model.mesh_vector @ qd0), contact.backlash)
    out = np.empty((n, 11))
    ev_t_all, ev_to_all = [], []
    n_events = n_exp = 0
    dummy_p = np.zeros((1, 11, 11))
    t_start = _time.perf_counter()
    with _Progress(progress, "run-up", 1) as bar:
        bar.start("stepping", sampling.duration)
        for start in range(0, n, _CHUNK_SAMPLES):
            m = min(_CHUNK_SAMPLES, n - start)
            steps = m * sps
            j = start * sps + np.arange(steps, dtype=float)
            tg = np.stack([(j + g) * h for g in _GAUSS], axis=1)
            phi = profile.angle_at(tg)
            kq = np.zeros((3, steps, 2))
            cq = np.zeros((3, steps, 2))
            kq[DRIVE] = model.mesh_stiffness_at(phi)
            kq[COAST] = contact.coast_stiffness_at(phi)
            cq[DRIVE], cq[COAST] = model.mesh_damping_at(kq[DRIVE]), model.mesh_damping_at(kq[COAST])
            fq = np.ascontiguousarray(j_eq * profile.acceleration_at(tg))
            ev_t = np.empty(4 * m + 64)
            ev_to = np.empty(4 * m + 64, dtype=np.int8)
            counts = np.zeros(3, dtype=np.int64)
            _, state = piecewise_chunk(dummy_p, np.zeros((3, steps), dtype=np.int64), kq, cq, fq, a_s, ak, a_c, a_f,
                                       False, pr, w0, h, contact.backlash, switch_tol * h, x, int(state), 0, m, sps,
                                       out[start:start + m], ev_t, ev_to, counts)
            k = int(min(counts[0], ev_t.size))
            ev_t_all.append(ev_t[:k] + start * sps * h)
            ev_to_all.append(ev_to[:k])
            n_events += int(counts[0])
            n_exp += int(counts[2])
            bar.fraction((start + m) / n)
    if not np.all(np.isfinite(out)):
        raise SolverError("run-up produced non-finite states (the step is too long for this parameter set)")
    wall = _time.perf_counter() - t_start
    time = np.arange(n) / sampling.fs
    q, qd = drive.join(out, time, a, ad)
    angle = profile.angle_at(time)
    forcing = (model.forcing[None, :] + np.outer(j_eq * profile.acceleration_at(time), e_m)
               - np.outer(profile.acceleration_at(time), model.mass_matrix @ model.rigid_mode))
    info = {"events_s": np.concatenate(ev_t_all), "events_to": np.concatenate(ev_to_all), "n_switches": n_events,
            "exponentials": n_exp, "steps": int(n * sps)}
    options = {"profile_times_s": profile.times.tolist(), "profile_speeds_rad_per_s": profile.speeds.tolist(),
               "profile": profile.description, "solver": "piecewise-runup", "fs_factor": float(fs_factor),
               "substeps": int(substeps), "backlash_m": contact.backlash,
               "initial": initial if isinstance(initial, str) else "state"}
    return _result(contact, sampling, q, qd, info, "piecewise-runup", wall, nominal_angle=angle, options=options,
                   time=time, forcing=forcing)
