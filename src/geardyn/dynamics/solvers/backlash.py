"""Registry entries of the backlash model's solvers (:mod:`geardyn.dynamics.nonlinear`).

``simulate(model, speed=..., duration=..., solver="piecewise", backlash=2b)`` runs the
piecewise-exact fast path, ``solver="scipy-events"`` the event-located reference; both take
the total play ``backlash`` (m, default 0) and optionally the coast-flank table
``coast_table`` (N/m on the model's grid; default the drive table, Kahraman & Singh's
symmetric law; :meth:`ContactModel.from_config <geardyn.dynamics.nonlinear.ContactModel.from_config>`
builds the reflected PEM table from a configuration). ``auto`` never picks them. Their
``info`` carries the contact model under ``"contact"``, from which ``simulate`` computes the
mesh force by the contact law.
"""

from __future__ import annotations

import numpy as np

from geardyn.dynamics.sampling import check_integration_steps, check_march_propagators
from geardyn.dynamics.solvers.registry import register_solver

__all__ = ["solve_backlash_events", "solve_backlash_piecewise"]


def _check_piecewise(sampling) -> None:
    check_integration_steps(sampling, "piecewise")
    check_march_propagators(sampling)


def _jsonable(info: dict) -> dict:
    out = {}
    for k, v in info.items():
        out[k] = v.tolist() if isinstance(v, np.ndarray) else v
    return out


@register_solver("piecewise", options=frozenset({"backlash", "coast_table", "switch_tol"}), stiff_safe=True,
                 takes_initial=True, auto_priority=None, check_size=_check_piecewise,
                 description="backlash model: exact on each contact state, switches located in the step")
def solve_backlash_piecewise(model, sampling, *, initial="static", progress: bool = False, backlash: float = 0.0,
                             coast_table=None, switch_tol: float = 1e-10):
    """:func:`geardyn.dynamics.nonlinear.solve_piecewise` on ``ContactModel(model, backlash, coast_table)``.

    Parameters
    ----------
    model
        The 6-DOF model (its table is the drive-flank stiffness).
    sampling
        The time grid.
    initial
        ``"static"``, ``"zero"`` or a pair of 6-vectors.
    progress
        A tqdm bar on stderr.
    backlash
        Total play 2b, m.
    coast_table
        Coast-flank stiffness on the model's grid, N/m (default the drive table).
    switch_tol
        Switch instants bracketed to this fraction of a step.
    """
    from geardyn.dynamics.nonlinear import ContactModel, solve_piecewise

    contact = ContactModel(model, backlash, coast_table)
    q, qd, info = solve_piecewise(contact, sampling, initial=initial, progress=progress, switch_tol=switch_tol)
    return q, qd, {**_jsonable(info), "contact": contact}


@register_solver("scipy-events", options=frozenset({"backlash", "coast_table", "rtol", "method"}), stiff_safe=False,
                 takes_initial=True, auto_priority=None,
                 check_size=lambda s: check_integration_steps(s, "scipy-events"),
                 description="backlash model: scipy solve_ivp with events at every contact switch (reference)")
def solve_backlash_events(model, sampling, *, initial="static", progress: bool = False, backlash: float = 0.0,
                          coast_table=None, rtol: float = 1e-10, method: str = "DOP853"):
    """:func:`geardyn.dynamics.nonlinear.solve_events` on ``ContactModel(model, backlash, coast_table)``.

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
    backlash
        Total play 2b, m.
    coast_table
        Coast-flank stiffness on the model's grid, N/m (default the drive table).
    rtol
        Relative tolerance.
    method
        ``"DOP853"``, ``"RK45"`` or ``"Radau"``.
    """
    from geardyn.dynamics.nonlinear import ContactModel, solve_events

    contact = ContactModel(model, backlash, coast_table)
    q, qd, info = solve_events(contact, sampling, initial=initial, rtol=rtol, method=method)
    return q, qd, {**_jsonable(info), "contact": contact}
