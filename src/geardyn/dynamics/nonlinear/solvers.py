"""Registry entries of the contact solvers (the backlash model's and the run-ups'), registered
when :mod:`geardyn.dynamics.simulate` (the dispatch) is imported.

``simulate(model, speed=..., duration=...)`` on a model with backlash
(:attr:`~geardyn.dynamics.GearDynamicsModel.backlash`, set by ``model_from_config`` from
``[dynamics] backlash`` or by ``simulate(..., backlash=2b)``) runs ``piecewise``, the
piecewise-exact fast path (``auto``); ``solver="scipy-events"`` is the event-located
reference. Both are contact solvers (``SolverSpec.contact``: the result carries the contact
channels) and both start, without an initial state, on the steady response
(``SolverSpec.steady_start``: the periodic orbit of
:func:`~geardyn.dynamics.nonlinear.frequency_response.response_at`). ``piecewise-runup``
integrates a speed profile (``simulate(model, profile=...)``, the linear law for a model
without backlash). A model without backlash runs on the contact solvers with play 0 and
k_c = k_d, the linear law.
"""

from __future__ import annotations

import numpy as np

from geardyn.dynamics.sampling import check_integration_steps, check_march_propagators
from geardyn.dynamics.solvers.registry import check_run_size, register_solver

__all__ = ["orbit_start", "solve_backlash_events", "solve_backlash_piecewise", "solve_runup"]


def _check_piecewise(sampling) -> None:
    check_integration_steps(sampling, "piecewise")
    check_march_propagators(sampling)


def _jsonable(info: dict) -> dict:
    out = {}
    for k, v in info.items():
        out[k] = v.tolist() if isinstance(v, np.ndarray) and k not in ("events_s", "events_to") else v
    return out


def orbit_start(model, sampling, *, fs_factor: float = 10.0, substeps: int = 1):
    """The state on the steady response at phase 0 (the contact solvers' start without an
    initial state): the periodic orbit found by
    :func:`~geardyn.dynamics.nonlinear.frequency_response.response_at` from the static
    deflection, or the state after its transient when the response is not periodic.

    Parameters
    ----------
    model
        The model (its backlash, :meth:`ContactModel.of <geardyn.dynamics.nonlinear.ContactModel.of>`).
    sampling
        The record's time grid (its speed).
    fs_factor, substeps
        Time-grid rule of the search.

    Returns
    -------
    start : (q̃0, q̃̇0), 6-vectors in m/rad and m/s, rad/s; info : ``steady_kind``,
    ``steady_multiple``, ``floquet_radius``, ``steady_note``.

    Raises
    ------
    ParameterError
        A search too long or too large at this speed (its transient is at least 40 table
        periods: at very low speed days of simulated time), before it starts.
    """
    from geardyn.dynamics.nonlinear import ContactModel, PiecewiseSystem
    from geardyn.dynamics.nonlinear.frequency_response import response_at, speed_sampling

    from geardyn.dynamics.nonlinear.frequency_response import check_response_size

    contact = ContactModel.of(model)
    speed = sampling.speed
    check_response_size(model, speed, fs_factor=fs_factor, substeps=substeps)  # before the search
    _, x, search = response_at(contact, speed, fs_factor=fs_factor, substeps=substeps)
    system = PiecewiseSystem(contact, speed_sampling(model, speed, fs_factor=fs_factor, substeps=substeps))
    q0, qd0 = system.drive.join(x[None, :], np.zeros(1), 0.0, 0.0)
    return (q0[0], qd0[0]), {"steady_kind": search.kind, "steady_multiple": int(search.multiple),
                             "floquet_radius": search.floquet_radius, "steady_note": search.note}


@register_solver("piecewise", options=frozenset({"switch_tol", "summaries"}), stiff_safe=True,
                 takes_initial=True, contact=True, steady_start=orbit_start, auto_priority=10,
                 check_size=_check_piecewise,
                 description="backlash model: exact on each contact state, switches located in the step")
def solve_backlash_piecewise(model, sampling, *, initial="static", progress: bool = False, switch_tol: float = 1e-10,
                             summaries: bool = True):
    """:func:`geardyn.dynamics.nonlinear.solve_piecewise` on the model's contact law.

    Parameters
    ----------
    model
        The 6-DOF model (its table is the drive-flank stiffness; its backlash and coast table
        the contact law, :meth:`ContactModel.of <geardyn.dynamics.nonlinear.ContactModel.of>`).
    sampling
        The time grid.
    initial
        ``"static"``, ``"zero"`` or a pair of 6-vectors.
    progress
        A tqdm bar on stderr.
    switch_tol
        Switch instants bracketed to this fraction of a step.
    summaries
        Integrate the channels over every step and contact piece (the result's averages).
    """
    from geardyn.dynamics.nonlinear import ContactModel, solve_piecewise

    q, qd, info = solve_piecewise(ContactModel.of(model), sampling, initial=initial, progress=progress,
                                  switch_tol=switch_tol, summaries=summaries)
    return q, qd, _jsonable(info)


@register_solver("scipy-events", options=frozenset({"rtol", "method"}), stiff_safe=False,
                 takes_initial=True, contact=True, steady_start=orbit_start, auto_priority=None,
                 check_size=lambda s: check_integration_steps(s, "scipy-events"),
                 description="backlash model: scipy solve_ivp with events at every contact switch (reference)")
def solve_backlash_events(model, sampling, *, initial="static", progress: bool = False, rtol: float = 1e-10,
                          method: str = "DOP853"):
    """:func:`geardyn.dynamics.nonlinear.solve_events` on the model's contact law.

    Parameters
    ----------
    model
        The 6-DOF model.
    sampling
        The time grid.
    initial
        ``"static"``, ``"zero"`` or a pair of 6-vectors.
    progress
        Unused (scipy reports no progress here).
    rtol
        Relative tolerance.
    method
        ``"DOP853"``, ``"RK45"`` or ``"Radau"``.
    """
    from geardyn.dynamics.nonlinear import ContactModel, solve_events
    from geardyn.dynamics.nonlinear.reference import initial_contact_state
    from geardyn.dynamics.solvers._system import initial_state

    contact = ContactModel.of(model)
    q0, qd0 = initial_state(model, initial)
    p = model.mesh_vector
    q, qd, info = solve_events(contact, sampling, initial=initial, rtol=rtol, method=method)
    info["initial_contact_state"] = initial_contact_state(float(p @ q0), float(p @ qd0), contact.backlash)
    return q, qd, _jsonable(info)


@register_solver("piecewise-runup", options=frozenset({"switch_tol"}), stiff_safe=True, takes_initial=True,
                 contact=True, speed_profile=True, auto_priority=10,
                 check_size=lambda s: check_run_size(s, "march"),
                 description="run-up or coast-down on a speed profile (backlash or linear law), the piecewise path")
def solve_runup(model, sampling, *, initial="static", progress: bool = False, profile=None, switch_tol: float = 1e-10):
    """:func:`geardyn.dynamics.nonlinear.runup.march_runup` on the model's contact law.

    Parameters
    ----------
    model
        The 6-DOF model.
    sampling
        The time grid (at the profile's highest speed).
    initial
        ``"static"``, ``"zero"`` or a pair of 6-vectors.
    progress
        A tqdm bar on stderr.
    profile
        The :class:`~geardyn.dynamics.nonlinear.speed_profile.SpeedProfile`.
    switch_tol
        Switch instants bracketed to this fraction of a step.
    """
    from geardyn.dynamics.nonlinear import ContactModel
    from geardyn.dynamics.nonlinear.runup import march_runup

    q, qd, info = march_runup(ContactModel.of(model), profile, sampling, initial=initial, progress=progress,
                              switch_tol=switch_tol)
    return q, qd, _jsonable(info)
