"""Runs of a :class:`~geardyn.dynamics.nonlinear.ContactModel`: ``simulate_backlash`` (constant
speed) and ``simulate_runup`` (a speed profile), each one call of
:func:`geardyn.dynamics.simulate.simulate` on the model that carries the contact law.

They sit above both the dispatch (:mod:`geardyn.dynamics.simulate`) and the contact solvers
(:mod:`geardyn.dynamics.nonlinear`), which import neither.
"""

from __future__ import annotations

import numpy as np

from geardyn.dynamics.nonlinear.mesh_force import ContactModel
from geardyn.dynamics.nonlinear.run import SOLVERS, model_of
from geardyn.dynamics.nonlinear.speed_profile import SpeedProfile
from geardyn.dynamics.results import SimulationResult
from geardyn.dynamics.simulate import simulate
from geardyn.checks import check_number
from geardyn.errors import ParameterError

__all__ = ["simulate_backlash", "simulate_runup"]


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
    if solver not in SOLVERS:
        raise ParameterError(f"solver={solver!r} must be one of {', '.join(SOLVERS)} with backlash")
    return simulate(model_of(contact), speed=speed, duration=duration, solver=solver, initial=initial,
                    fs_factor=fs_factor, min_samples_per_mesh=min_samples_per_mesh,
                    samples_per_mesh=samples_per_mesh, substeps=substeps, progress=progress, rtol=rtol)


def simulate_runup(contact: ContactModel, profile: SpeedProfile, *, fs_factor: float = 10.0,
                   min_samples_per_mesh: int = 32, substeps: int = 1, initial="static", progress: bool = False,
                   switch_tol: float = 1e-10):
    """Simulate a run-up or coast-down: ``simulate(model, profile=profile)`` on the contact
    law ``contact`` (the one entry point, :func:`geardyn.dynamics.simulate`).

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
    SimulationResult
        With the contact channels, ``nominal_angle`` φ(t), ``tacho`` and the profile in
        ``options``.

    Raises
    ------
    ParameterError
        Not a ContactModel or a SpeedProfile, a grid option that is not a positive number
        (an integer >= 1 for the counts), or a run above the size limits.
    SolverError
        Non-finite states.
    """
    if not isinstance(contact, ContactModel):
        raise ParameterError(f"contact={type(contact).__name__} must be a ContactModel")
    if not isinstance(profile, SpeedProfile):
        raise ParameterError(f"profile={type(profile).__name__} must be a SpeedProfile")
    check_number("fs_factor", fs_factor, bound="positive")
    check_number("switch_tol", switch_tol, bound="positive")
    for name, value in (("min_samples_per_mesh", min_samples_per_mesh), ("substeps", substeps)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ParameterError(f"{name}={value!r} must be an integer >= 1")
    return simulate(model_of(contact), profile=profile, solver="piecewise-runup", fs_factor=fs_factor,
                    min_samples_per_mesh=min_samples_per_mesh, substeps=substeps, initial=initial, progress=progress,
                    switch_tol=switch_tol)
