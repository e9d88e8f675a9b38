"""Fast path of the backlash model: exact on each linear piece, switches located in the step.

In each contact state the system is linear, with coefficients periodic in the table
period: drive contact is the linear model itself, separation the structure alone (no mesh
stiffness or damping) and coast contact the linear model with the coast-flank table and the
constant offset force −k_c 2b p (carried by the augmented column of the scaled 11-state).
So each state gets the Magnus-4 step propagators of :func:`~geardyn.dynamics.solvers._system.
step_propagators` on the same period grid (one set per state, built once and reused by
every period); the march applies the current state's propagator and, when a step ends in
another state, locates the switch instant inside the step by a safeguarded Newton iteration
on δ(τ), each iterate propagated exactly on its piece by a Magnus-4 exponential of the
partial step, to a bracket of ``switch_tol`` (default 1e-10 of a step; the δ error at the
switch is then δ̇·1e-10 h, far below the Magnus error), and finishes the step in the new
state (:mod:`~geardyn.dynamics.nonlinear._kernels`).

Limits. A switch is found when a step ends on the other side of a boundary: a graze that
enters and leaves a state within one step (δ dipping below 0 for less than a step) is not
seen, as in any event-locating integrator that tests step ends (scipy's included); the
step is 1/(fs_factor·f_max) or shorter, so such grazes carry negligible impulse.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg

from geardyn.dynamics.nonlinear.mesh_force import COAST, DRIVE, SEPARATED, ContactModel
from geardyn.dynamics.nonlinear.reference import initial_contact_state
from geardyn.dynamics.sampling import Sampling
from geardyn.dynamics.solvers._system import _GAUSS, ReducedSystem, initial_state, step_propagators
from geardyn.dynamics.solvers.exponential import _Progress
from geardyn.errors import ParameterError, SolverError

__all__ = ["PiecewiseSystem", "solve_piecewise"]

_CHUNK = 1 << 14  # output samples per compiled call (progress granularity)


@dataclass(frozen=True)
class _OffsetSystem(ReducedSystem):
    """The coast-contact system: the coast table, the drive system's scaling, and the
    backlash offset force −k_c 2b p folded into the stiffness part (it multiplies k_c)."""

    offset: float = 0.0
    scale: float = 1.0

    @cached_property
    def omega0(self) -> float:
        return self.scale  # one scaling for every state, so states carry over at switches

    @cached_property
    def parts(self):
        a_s, a_k, a_c = super().parts
        a_k = a_k.copy()
        # F = k_c (δ + 2b) + c δ̇: the constant k_c 2b enters through the augmented state 1
        a_k[5:10, 10] = -self.mass_inv @ self.mesh_vector * self.offset / self.omega0
        return a_s, a_k, a_c


@dataclass(frozen=True)
class PiecewiseSystem:
    """The three contact states' step propagators on one sampling grid.

    Parameters
    ----------
    contact
        The backlash model.
    sampling
        The time grid (its steps hold the table's nodes).
    """

    contact: ContactModel
    sampling: Sampling

    @cached_property
    def drive(self) -> ReducedSystem:
        return ReducedSystem(self.contact.model)

    @cached_property
    def coast(self) -> _OffsetSystem:
        return _OffsetSystem(self.contact.coast_model, offset=self.contact.backlash, scale=self.drive.omega0)

    @cached_property
    def arrays(self) -> dict:
        """Everything the compiled loop reads (built once per contact model and grid)."""
        s = self.sampling
        model = self.contact.model
        n = s.steps_per_period
        p_d, _, i_d, _ = step_propagators(self.drive, s)
        p_c, _, i_c, _ = step_propagators(self.coast, s)
        a_s, a_k, a_c = self.drive.parts
        p_s = scipy.linalg.expm(a_s * s.step)[None]
        P = np.ascontiguousarray(np.concatenate([p_d, p_c, p_s]))
        idx = np.empty((3, n), dtype=np.int64)
        idx[DRIVE] = i_d
        idx[COAST] = i_c + p_d.shape[0]
        idx[SEPARATED] = p_d.shape[0] + p_c.shape[0]
        dphi = model.stiffness_period / n
        j = np.arange(n, dtype=float)
        kq = np.zeros((3, n, 2))
        cq = np.zeros((3, n, 2))
        for state, m in ((DRIVE, model), (COAST, self.contact.coast_model)):
            k = np.stack([m.mesh_stiffness_at((j + g) * dphi) for g in _GAUSS], axis=1)
            kq[state], cq[state] = k, m.mesh_damping_at(k)
        ak = np.zeros((3, 11, 11))
        ak[DRIVE] = a_k
        ak[COAST] = self.coast.parts[1]
        return {"P": P, "idx": idx, "kq": kq, "cq": cq, "fq": np.zeros((n, 2)), "a_s": np.ascontiguousarray(a_s),
                "ak": ak, "a_c": np.ascontiguousarray(a_c), "a_f": np.zeros((11, 11)),
                "pr": np.ascontiguousarray(self.drive.mesh_vector), "w0": float(self.drive.omega0),
                "n_propagators": int(P.shape[0])}

    def march(self, x: np.ndarray, state: int, n_out: int, *, j0: int = 0, switch_tol: float = 1e-10,
              bar=None, event_capacity: int | None = None):
        """March ``n_out`` output samples from the scaled state ``x`` (updated in place).

        Parameters
        ----------
        x
            (11,) scaled reduced state at global step ``j0``; on return the state after.
        state
            Contact state at the start.
        n_out
            Output samples.
        j0
            Global step index of ``x`` (its phase in the table period).
        switch_tol
            Switch-time bracket, in steps.
        bar
            Optional progress with ``fraction(f)``.
        event_capacity
            Switch events stored (all are counted); default 4 per output sample + 64.

        Returns
        -------
        out : (n_out, 11) states; state : the contact state at the end; events : (times s,
        states entered) from the first step; counts : (events, capped steps, partial
        exponentials); j : the global step reached.
        """
        from geardyn.dynamics.nonlinear._kernels import piecewise_chunk  # numba: compiled on first use

        a = self.arrays
        s = self.sampling
        cap = 4 * n_out + 64 if event_capacity is None else int(event_capacity)
        ev_t = np.empty(cap)
        ev_to = np.empty(cap, dtype=np.int8)
        counts = np.zeros(3, dtype=np.int64)
        out = np.empty((n_out, 11))
        j = j0
        for start in range(0, n_out, _CHUNK):
            m = min(_CHUNK, n_out - start)
            j, state = piecewise_chunk(a["P"], a["idx"], a["kq"], a["cq"], a["fq"], a["a_s"], a["ak"], a["a_c"],
                                       a["a_f"], True, a["pr"], a["w0"], s.step, self.contact.backlash,
                                       switch_tol * s.step, x, int(state), j, m, s.steps_per_sample,
                                       out[start:start + m], ev_t, ev_to, counts)
            if bar is not None:
                bar.fraction((start + m) / n_out)
        n_ev = int(min(counts[0], cap))
        return out, int(state), (ev_t[:n_ev].copy(), ev_to[:n_ev].copy()), counts.copy(), j


def solve_piecewise(contact: ContactModel, sampling: Sampling, *, initial="static", progress: bool = False,
                    switch_tol: float = 1e-10):
    """Time-march the backlash model with the piecewise-exact fast path.

    Parameters
    ----------
    contact
        The backlash model.
    sampling
        The time grid (k at the nominal angle Ω t).
    initial
        ``"static"``, ``"zero"`` or a pair (q̃0, q̃̇0) of 6-vectors (m/rad, m/s and rad/s).
    progress
        A tqdm bar on stderr.
    switch_tol
        Switch instants are bracketed to this fraction of a step (default 1e-10).

    Returns
    -------
    q, qd : (n_samples, 6) deviation displacements and velocities; info : dict with
    ``events_s`` (switch times, s), ``events_to`` (states entered), ``n_switches`` and
    counters.

    Raises
    ------
    ParameterError
        A switch tolerance outside (0, 0.01].
    SolverError
        Non-finite states (a step too long for the parameter set).
    """
    if not (0 < switch_tol <= 0.01):
        raise ParameterError(f"switch_tol={switch_tol!r} (fraction of a step) must lie in (0, 0.01]")
    model = contact.model
    system = PiecewiseSystem(contact, sampling)
    q0, qd0 = initial_state(model, initial)
    a, ad, x = system.drive.split(q0, qd0)
    p = model.mesh_vector
    state = initial_contact_state(float(p @ q0), float(p @ qd0), contact.backlash)
    n = sampling.n_samples
    with _Progress(progress, "piecewise", 2) as bar:
        bar.start("propagators", sampling.period_time)
        system.arrays  # noqa: B018 - build before stepping (its own progress phase)
        bar.start("stepping", sampling.duration)
        out, state, (ev_t, ev_to), counts, _ = system.march(x, state, n, switch_tol=switch_tol, bar=bar)
    if not np.all(np.isfinite(out)):
        raise SolverError("piecewise produced non-finite states (the step is too long for this parameter set)")
    time = np.arange(n) / sampling.fs
    q, qd = system.drive.join(out, time, a, ad)
    return q, qd, {"n_propagators": system.arrays["n_propagators"], "steps": int(n * sampling.steps_per_sample),
                   "events_s": ev_t, "events_to": ev_to, "n_switches": int(counts[0]),
                   "capped_steps": int(counts[1]), "partial_exponentials": int(counts[2]),
                   "final_state": state}



