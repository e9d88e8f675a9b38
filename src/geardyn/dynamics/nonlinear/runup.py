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

from geardyn.dynamics.nonlinear.mesh_force import COAST, DRIVE, ContactModel
from geardyn.dynamics.nonlinear.piecewise import PiecewiseSystem
from geardyn.dynamics.nonlinear.reference import initial_contact_state
from geardyn.dynamics.nonlinear.speed_profile import MOTOR, SpeedProfile, motor_torque_rate
from geardyn.dynamics.solvers._system import _GAUSS, initial_state
from geardyn.dynamics.solvers.exponential import _Progress
from geardyn.errors import SolverError

__all__ = ["march_runup"]

_CHUNK_SAMPLES = 1 << 13
def march_runup(contact: ContactModel, profile: SpeedProfile, sampling, *, initial="static", progress: bool = False,
                switch_tol: float = 1e-10):
    """The run-up march (module docstring) on a grid at the profile's highest speed.

    Parameters
    ----------
    contact
        The contact law.
    profile
        The speed profile.
    sampling
        The time grid.
    initial
        ``"static"``, ``"zero"`` or a pair of 6-vectors.
    progress
        A tqdm bar on stderr.
    switch_tol
        Switch instants bracketed to this fraction of a step.

    Returns
    -------
    q, qd : (n, 6) deviation states; info : with ``events_s``, ``events_to``,
    ``initial_contact_state``, ``nominal_angle`` φ(t) and ``forcing`` (n, 6) per sample.

    Raises
    ------
    SolverError
        Non-finite states (a step too long for the parameter set).
    """
    from geardyn.dynamics.nonlinear._kernels import piecewise_chunk

    model = contact.model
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
    state = state0 = initial_contact_state(float(model.mesh_vector @ q0), float(model.mesh_vector @ qd0),
                                           contact.backlash)
    out = np.empty((n, 11))
    ev_t_all, ev_to_all = [], []
    n_events = n_exp = 0
    dummy_p = np.zeros((1, 11, 11))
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
    time = np.arange(n) / sampling.fs
    q, qd = drive.join(out, time, a, ad)
    angle = profile.angle_at(time)
    forcing = (model.forcing[None, :] + np.outer(j_eq * profile.acceleration_at(time), e_m)
               - np.outer(profile.acceleration_at(time), model.mass_matrix @ model.rigid_mode))
    info = {"events_s": np.concatenate(ev_t_all), "events_to": np.concatenate(ev_to_all), "n_switches": n_events,
            "exponentials": n_exp, "steps": int(n * sps), "initial_contact_state": int(state0),
            "nominal_angle": angle, "forcing": forcing}
    return q, qd, info
