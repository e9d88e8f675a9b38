"""``simulate_backlash``: a constant-speed run of the backlash model, as a result file.

The result is a :class:`~geardyn.dynamics.results.SimulationResult` (the same channels, the
same NetCDF layout) with the contact channels added: the contact state per sample, the
coast-flank stiffness, the loaded static transmission error and the switch instants, and
the contact figures in its summary (contact-loss fraction, impacts per pinion revolution,
mesh-force range).
"""

from __future__ import annotations

import json
import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from geardyn.dynamics.nonlinear.mesh_force import COAST, DRIVE, SEPARATED, ContactModel, contact_state
from geardyn.dynamics.results import SimulationResult
from geardyn.dynamics.sampling import check_run_size, model_sampling
from geardyn.errors import ParameterError

__all__ = ["NonlinearResult", "contact_summary", "simulate_backlash"]

SOLVERS = ("piecewise", "scipy-events")


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class NonlinearResult(SimulationResult):
    """A record of the backlash model (see :class:`~geardyn.dynamics.results.SimulationResult`).

    Attributes
    ----------
    time, displacement, velocity, acceleration, dte, mesh_force, mesh_stiffness, model, sampling, solver, options, info, wall_time, averages
        As in :class:`~geardyn.dynamics.results.SimulationResult` (``mesh_force`` by the
        contact law, ``mesh_stiffness`` the drive-flank k_d at the nominal angle).
    contact
        The backlash model.
    contact_state
        (n,) int8: 0 drive-flank contact, 1 separated, 2 coast-flank contact.
    coast_stiffness
        (n,) k_c at the samples' angles, N/m.
    static_te
        (n,) the loaded static transmission error F_m/k_d(φ) along the contact path, m
        (F_m = T_m/r_b1: the mesh deflection the same load gives without dynamics).
    switch_times, switch_to
        Contact switches: instants (s) and the states entered.
    nominal_angle
        (n,) the nominal pinion angle at which k was read, rad.
    tacho
        (n,) a once-per-revolution tachometer channel (1 in the sample where the nominal pinion
        angle passes a multiple of 2π, else 0).
    """

    contact: ContactModel | None = field(default=None, repr=False)
    contact_state: np.ndarray | None = field(default=None, repr=False)
    coast_stiffness: np.ndarray | None = field(default=None, repr=False)
    static_te: np.ndarray | None = field(default=None, repr=False)
    switch_times: np.ndarray | None = field(default=None, repr=False)
    switch_to: np.ndarray | None = field(default=None, repr=False)
    nominal_angle: np.ndarray | None = field(default=None, repr=False)
    tacho: np.ndarray | None = field(default=None, repr=False)

    def summary(self) -> dict:
        """The linear summary plus :func:`contact_summary`."""
        out = super().summary()
        out.update(contact_summary(self))
        return out

    def _dataset_parts(self):
        """The linear record's variables and attributes plus the contact channels and
        attributes (what :meth:`to_dataset` holds and :meth:`save` writes)."""
        data, coords, attrs = super()._dataset_parts()
        data["contact_state"] = ("time", self.contact_state.astype(np.int8),
                                 {"long_name": "contact state", "flag_values": "0 1 2",
                                  "flag_meanings": "drive_flank separated coast_flank"})
        data["coast_stiffness"] = ("time", self.coast_stiffness, {"units": "N/m", "long_name": "coast-flank k_c(t)"})
        data["static_te"] = ("time", self.static_te, {"units": "m", "long_name": "loaded static transmission error"})
        data["nominal_angle"] = ("time", self.nominal_angle, {"units": "rad", "long_name": "nominal pinion angle"})
        data["tacho"] = ("time", self.tacho.astype(np.int8), {"long_name": "once-per-revolution tachometer pulse"})
        data["switch_time"] = ("switch", self.switch_times, {"units": "s", "long_name": "contact switch instants"})
        data["switch_to"] = ("switch", self.switch_to.astype(np.int8), {"long_name": "contact state entered"})
        data["coast_table"] = ("table_angle", np.asarray(self.contact.coast_table), {"units": "N/m"})
        attrs["backlash_m"] = self.contact.backlash
        attrs["contact_summary_json"] = json.dumps(contact_summary(self), sort_keys=True)
        return data, coords, attrs


def contact_summary(result: NonlinearResult) -> dict:
    """Contact figures of a record (units in the keys).

    Parameters
    ----------
    result
        A :class:`NonlinearResult`.

    Returns
    -------
    dict with ``backlash_m``, ``contact_loss_fraction`` (time out of drive-flank contact),
    ``coast_contact_fraction``, ``impacts_per_rev`` (entries into contact per pinion
    revolution), ``n_impacts``, ``impact_regime`` and ``rms_static_te_m``/``mean_static_te_m``.
    """
    st = result.contact_state
    b = result.contact.backlash
    to = result.switch_to
    impacts = int(np.sum(np.isin(to, (DRIVE, COAST)))) if b > 0 else int(to.size)
    revs = float(result.nominal_angle[-1] - result.nominal_angle[0] + result.sampling.speed / result.fs) / (2 * np.pi)
    if np.any(st == COAST):
        regime = "double-sided"
    elif np.any(st == SEPARATED) or to.size:
        regime = "single-sided"
    else:
        regime = "no impact"
    return {
        "backlash_m": b,
        "contact_loss_fraction": float(np.mean(st != DRIVE)),
        "coast_contact_fraction": float(np.mean(st == COAST)),
        "n_impacts": impacts,
        "impacts_per_rev": impacts / revs if revs > 0 else 0.0,
        "impact_regime": regime,
        "mean_static_te_m": float(np.mean(result.static_te)),
        "rms_static_te_m": float(np.sqrt(np.mean(result.static_te**2))),
    }


def tacho_channel(angle: np.ndarray) -> np.ndarray:
    """1 in each sample whose nominal angle first reaches a new multiple of 2π (0 at t = 0).

    Parameters
    ----------
    angle
        Nominal pinion angle per sample, rad (non-decreasing).
    """
    rev = np.floor(np.asarray(angle) / (2 * np.pi) + 1e-12)
    out = np.zeros(rev.size, dtype=np.int8)
    out[0] = 1
    out[1:] = rev[1:] > rev[:-1]
    return out


def simulate_backlash(contact: ContactModel, *, speed: float, duration: float, solver: str = "piecewise",
                      initial=None, fs_factor: float = 10.0, min_samples_per_mesh: int = 32,
                      samples_per_mesh: int | None = None, substeps: int = 1, progress: bool = False,
                      rtol: float | None = None) -> NonlinearResult:
    """A constant-speed run of the backlash model: its steady response, or a transient.

    Parameters
    ----------
    contact
        The backlash model.
    speed
        Pinion speed Ω, rad/s.
    duration
        Record length, s.
    solver
        ``"piecewise"`` (the fast path) or ``"scipy-events"`` (the event-located reference).
    initial
        None: the steady response (the record starts on the periodic orbit found by
        :func:`~geardyn.dynamics.nonlinear.frequency_response.response_at` from the static
        deflection, or after its transient when the response is not periodic; ``info``
        says which); ``"static"``, ``"zero"`` or a pair (q̃0, q̃̇0) of 6-vectors (m/rad, m/s
        and rad/s) for a transient.
    fs_factor, min_samples_per_mesh, samples_per_mesh, substeps
        Time-grid rule (:func:`~geardyn.dynamics.sampling.choose_sampling`).
    progress
        A tqdm bar on stderr.
    rtol
        Relative tolerance of ``scipy-events`` (default 1e-10).

    Returns
    -------
    NonlinearResult

    Raises
    ------
    ParameterError
        An unknown solver, an option the solver does not take, or a run above the size limits.
    SolverError
        A failed integration.
    """
    from geardyn.dynamics.nonlinear.piecewise import solve_piecewise
    from geardyn.dynamics.nonlinear.reference import solve_events

    if solver not in SOLVERS:
        raise ParameterError(f"solver={solver!r} must be one of {', '.join(SOLVERS)} with backlash")
    if rtol is not None and solver != "scipy-events":
        raise ParameterError("rtol is an option of solver 'scipy-events' only")
    if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0):
        raise ParameterError(f"speed={speed!r} rad/s must be finite and > 0")
    model = contact.model
    sampling = model_sampling(model, speed=float(speed), duration=float(duration), fs_factor=fs_factor,
                              min_samples_per_mesh=min_samples_per_mesh, samples_per_mesh=samples_per_mesh,
                              substeps=substeps)
    check_run_size(sampling, "march" if solver == "piecewise" else "scipy-radau")
    t0 = _time.perf_counter()
    start, steady = initial, {}
    if initial is None:
        from geardyn.dynamics.nonlinear.frequency_response import _check_sweep_size, response_at, speed_sampling
        from geardyn.dynamics.nonlinear.piecewise import PiecewiseSystem

        # the steady start marches a transient of >= 40 table periods: at a very low speed that
        # record, not the run's, is the one that does not fit (refused before any work)
        _check_sweep_size(model, np.array([float(speed)]), fs_factor=fs_factor, substeps=substeps,
                          transient_time=None)
        resp, x, search = response_at(contact, float(speed), fs_factor=fs_factor, substeps=substeps)
        system = PiecewiseSystem(contact, speed_sampling(model, float(speed), fs_factor=fs_factor, substeps=substeps))
        q0, qd0 = system.drive.join(x[None, :], np.zeros(1), 0.0, 0.0)
        start = (q0[0], qd0[0])
        steady = {"steady_kind": search.kind, "steady_multiple": int(search.multiple),
                  "floquet_radius": search.floquet_radius, "steady_note": search.note}
    if solver == "piecewise":
        q, qd, info = solve_piecewise(contact, sampling, initial=start, progress=progress)
    else:
        q, qd, info = solve_events(contact, sampling, initial=start, rtol=1e-10 if rtol is None else rtol)
    info.update(steady)
    wall = _time.perf_counter() - t0
    return _result(contact, sampling, q, qd, info, solver, wall, nominal_angle=speed * np.arange(q.shape[0]) / sampling.fs,
                   options={"speed": float(speed), "duration": float(duration), "solver": solver,
                            "initial": initial if initial is None or isinstance(initial, str) else "state", "fs_factor": float(fs_factor),
                            "substeps": int(substeps), "backlash_m": contact.backlash})


def _result(contact, sampling, q, qd, info, solver, wall, *, nominal_angle, options, time=None, forcing=None):
    """Derived channels of a record (shared by constant-speed runs and run-ups)."""
    model = contact.model
    n = q.shape[0]
    time = np.arange(n) / sampling.fs if time is None else time
    p = model.mesh_vector
    dte, dte_dot = q @ p, qd @ p
    kd = model.mesh_stiffness_at(nominal_angle)
    kc = contact.coast_stiffness_at(nominal_angle)
    force = contact.force(dte, dte_dot, nominal_angle)
    f = model.forcing if forcing is None else forcing
    acc = (f - qd @ model.structural_damping - q @ model.structural_stiffness - np.outer(force, p)) \
        / np.diag(model.mass_matrix)
    st = contact_state(dte, contact.backlash)
    f_m = model.params.input_torque / model.pinion_base_radius
    events_t = np.asarray(info.pop("events_s", np.empty(0)), dtype=float)
    events_to = np.asarray(info.pop("events_to", np.empty(0)), dtype=np.int8)
    info = {k: v for k, v in info.items() if isinstance(v, (int, float, str, bool))}
    return NonlinearResult(
        time=time, displacement=q, velocity=qd, acceleration=acc, dte=dte, mesh_force=force, mesh_stiffness=kd,
        model=model, sampling=sampling, solver=solver, options=options, info=info, wall_time=wall,
        contact=contact, contact_state=st, coast_stiffness=kc, static_te=f_m / kd, switch_times=events_t,
        switch_to=events_to, nominal_angle=np.asarray(nominal_angle, dtype=float), tacho=tacho_channel(nominal_angle),
    )
