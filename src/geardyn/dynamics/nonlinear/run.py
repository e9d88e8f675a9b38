"""``simulate_backlash``: a constant-speed run of a :class:`ContactModel`, through ``simulate``.

The result is a :class:`~geardyn.dynamics.results.SimulationResult` (the same channels, the
same NetCDF layout) with the contact channels: the contact state per sample, the
coast-flank stiffness, the loaded static transmission error and the switch instants, and
the contact figures in its summary (contact-loss fraction, impacts per pinion revolution,
mesh-force range). ``simulate(model_from_config(cfg), ...)`` of a config with ``[dynamics]
backlash`` gives the same result: the model carries its contact law.
"""

from __future__ import annotations

import numpy as np

from geardyn.dynamics.model import GearDynamicsModel
from geardyn.dynamics.nonlinear.mesh_force import ContactModel
from geardyn.dynamics.results import SimulationResult, contact_summary
from geardyn.errors import ParameterError

__all__ = ["NonlinearResult", "contact_summary", "model_of", "simulate_backlash", "tacho_channel"]

SOLVERS = ("piecewise", "scipy-events")


# one result type: a contact run is a SimulationResult with its contact channels
NonlinearResult = SimulationResult


def model_of(contact: ContactModel) -> GearDynamicsModel:
    """The model that carries the contact law ``contact``: its own model when that is the
    linear law of a linear model (play 0, k_c = k_d), else the model with the play and the
    coast table (:meth:`GearDynamicsModel.with_backlash`).

    Parameters
    ----------
    contact
        The contact law.
    """
    m = contact.model
    if m.backlash is None and contact.backlash == 0.0 and np.array_equal(contact.coast_table, m.stiffness):
        return m
    return m.with_backlash(contact.backlash, contact.coast_table)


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
                      rtol: float | None = None) -> SimulationResult:
    """A constant-speed run of the backlash model: ``simulate`` on the model that carries
    ``contact`` (the one entry point, :func:`geardyn.dynamics.simulate`).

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
    SimulationResult
        With the contact channels.

    Raises
    ------
    ParameterError
        An unknown solver, an option the solver does not take, or a run above the size limits.
    SolverError
        A failed integration.
    """
    from geardyn.dynamics.simulate import simulate

    if solver not in SOLVERS:
        raise ParameterError(f"solver={solver!r} must be one of {', '.join(SOLVERS)} with backlash")
    return simulate(model_of(contact), speed=speed, duration=duration, solver=solver, initial=initial,
                    fs_factor=fs_factor, min_samples_per_mesh=min_samples_per_mesh,
                    samples_per_mesh=samples_per_mesh, substeps=substeps, progress=progress, rtol=rtol)
