"""Fast solvers: Magnus time-marching (``march``) and the periodic steady state (``steady``).

Both step on the integration grid of :class:`~geardyn.dynamics.sampling.Sampling` with the
step propagators of :func:`~geardyn.dynamics.solvers._system.step_propagators` (products of
4th-order Magnus substeps, more of them where a step needs it) in the 5-DOF reduced, scaled,
forcing-augmented state (11 entries). Because the model is linear with coefficients periodic
in the table period, one period of propagators serves the whole record. Everything is plain
numpy (no JIT): the chains of propagators are formed in blocks, each Python-level step a
batched product (:mod:`~geardyn.dynamics.solvers._linalg`), and a march over many periods
propagates all period starts side by side.

Adding nonlinear contact later (contact loss, backlash)
--------------------------------------------------------
With backlash b the mesh force becomes F = k(t) g(δ) + c(t) δ̇ [contact], with the dead zone
g(δ) = δ − (b/2) sign(δ) for |δ| > b/2, else 0. The system is then piecewise linear: in each
contact state (drive-side contact, separated, back-side contact) it is this module's linear
system with k, c replaced by 0 when separated and a constant offset force ±k b/2 added to the
augmented forcing column. The plan: (1) precompute one propagator set per contact state on
the same period grid (same deduplication); (2) step sequentially (a Python loop of mat-vecs, or blocks
between switching events), after each step evaluate δ = p_rᵀ z; when it crosses ±b/2, locate
the crossing time inside the step by a cubic Hermite root from the step's end states and
velocities, take the partial steps with exponentials of the shortened step
(``_linalg.expm_batch`` on one matrix), and continue with the new state's propagators; (3) replace ``steady`` by shooting on the one-period map (Newton on
x0, Jacobian = the switched system's monodromy), since superposition no longer holds.
"""

from __future__ import annotations

import sys

import numpy as np

from geardyn.dynamics.model import GearDynamicsModel
from geardyn.dynamics.sampling import Sampling, check_march_propagators, check_period_propagators
from geardyn.dynamics.solvers._linalg import chain_product, prefix_states
from geardyn.dynamics.solvers._system import ReducedSystem, initial_state, step_propagators
from geardyn.dynamics.solvers.registry import register_solver
from geardyn.errors import SolverError

__all__ = ["solve_march", "solve_steady"]

_GROUP_BYTES = 64 * 1024**2  # node states held at once while a long march is expanded
_SUM_CHUNK = 1 << 14  # steps per gather of inner propagators (~47 MB)


class _Progress:
    """A tqdm bar on stderr in simulated seconds, through the phases of a solve.

    Each phase (propagators, monodromy product, stepping) covers a span of simulated time and
    the bar shows how much of it is done, e.g. ``steady 2/3 monodromy: 40%|... 0.024/0.06 s``.
    """

    def __init__(self, enabled: bool, name: str, n_phases: int):
        self.name, self.n_phases, self.phase = name, n_phases, 0
        self.span = 1.0
        if not enabled:  # no bar: not even tqdm's import (~40 ms of a short command)
            self.bar = _NoBar()
            return
        from tqdm import tqdm

        self.bar = tqdm(total=1.0, file=sys.stderr, leave=False, unit="s",
                        bar_format="{desc}{percentage:3.0f}%|{bar}| {n:.4g}/{total:.4g} s "
                        "simulated [{elapsed}<{remaining}]")

    def start(self, label: str, span: float) -> None:
        """Begin the next phase, which covers ``span`` s of simulated time."""
        self.phase += 1
        self.span = float(span)
        self.bar.set_description(f"{self.name} {self.phase}/{self.n_phases} {label}", refresh=False)
        self.bar.reset(total=self.span)

    def fraction(self, done: float) -> None:
        """The current phase is ``done`` (0..1) complete."""
        self.bar.n = min(done, 1.0) * self.span
        self.bar.refresh()

    def close(self) -> None:
        self.bar.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class _NoBar:
    """The part of tqdm's interface that :class:`_Progress` uses, doing nothing."""

    n = 0.0

    def set_description(self, desc, refresh=True) -> None:
        pass

    def reset(self, total=None) -> None:
        pass

    def refresh(self) -> None:
        pass

    def close(self) -> None:
        pass


def _sums(system: ReducedSystem, sampling: Sampling, inner: np.ndarray, index: np.ndarray, states: np.ndarray,
          t0: float) -> dict:
    """Quadrature sums of the channels over the steps from states[0] (node states 0..N, the
    steps using P[index[0..N−1]]), with the states at each step's points 1/4, 1/2, 3/4 from
    the inner propagators (in chunks, so no (N, 3, 11, 11) gather is formed)."""
    from geardyn.dynamics.integrals import step_sums

    h = sampling.step
    n = index.size
    pts = np.empty((n, 3, 11))
    for lo in range(0, n, _SUM_CHUNK):
        hi = min(n, lo + _SUM_CHUNK)
        pts[lo:hi] = np.einsum("nkij,nj->nki", inner[index[lo:hi]], states[lo:hi])
    return step_sums(system, sampling.speed, t0, h, states[:n + 1], pts)


@register_solver("march", takes_initial=True, stiff_safe=True, auto_priority=20,
                 check_size=check_march_propagators,
                 description="transient from an initial state (default: the static deflection), exponential steps")
def solve_march(model: GearDynamicsModel, sampling: Sampling, *, initial="static", progress: bool = False):
    """Time-march from an initial state with exponential steps (transients included).

    Parameters
    ----------
    model
        The model.
    sampling
        Its time grid.
    initial
        ``"static"`` (static deflection at k(0), at rest), ``"zero"`` or a pair of 6-vectors
        (q̃0 in m/rad, q̃̇0 in m/s, rad/s).
    progress
        Show a tqdm bar on stderr.

    Returns
    -------
    q, qd : (n_samples, 6) deviation displacements and velocities; info : dict (its
    ``"sums"`` entry, the quadrature sums of :mod:`geardyn.dynamics.integrals` over every step, is
    taken out by ``simulate``).

    Raises
    ------
    SolverError
        Non-finite states (a parametrically unstable or badly scaled set).
    """
    system = ReducedSystem(model)
    q0, qd0 = initial_state(model, initial)
    a, ad, x = system.split(q0, qd0)
    n = sampling.n_samples
    sps = sampling.steps_per_sample
    n_steps = (n - 1) * sps  # the last sample is reached after this many steps
    period = sampling.steps_per_period
    with _Progress(progress, "march", 2) as bar:
        # a record shorter than one stiffness period only needs its own steps' propagators
        bar.start("propagators", min(max(n_steps, 1), period) * sampling.step)
        p, inner, index, pinfo = step_propagators(system, sampling, n_steps=max(n_steps, 1),
                                                 progress=bar.fraction)
        bar.start("stepping", sampling.duration)
        sums = []
        if n_steps <= index.size:
            nodes = prefix_states(p, index[:n_steps], x)
            out = nodes[::sps]
            if n_steps:
                sums.append(_sums(system, sampling, inner, index[:n_steps], nodes, 0.0))
        else:
            out = _march_periods(system, sampling, p, inner, index, x, n_steps, (a, ad), sums, bar)
        bar.fraction(1.0)
    if not np.all(np.isfinite(out)):
        raise SolverError("march produced non-finite states (a parametrically unstable or badly scaled set)")
    time = np.arange(n) / sampling.fs
    q, qd = system.join(out, time, a, ad)
    info = {"n_propagators": int(p.shape[0]), "steps": int(n_steps), **pinfo}
    if sums:
        info["sums"] = sums
    return q, qd, info


def _march_periods(system, sampling, p, inner, index, x, n_steps, rigid, sums, bar) -> np.ndarray:
    """Output states of a march over several periods of the propagator sequence; appends
    the quadrature sums of each period to ``sums``.

    The period starts follow from the monodromy matrix in sequence (one mat-vec per period);
    then all periods are expanded side by side, a group of them per call, so the work is a
    few batched products per step of one period, not per step of the record."""
    period = index.size
    sps = sampling.steps_per_sample
    phi = chain_product(p, index)
    n_periods = -(-n_steps // period)
    starts = np.empty((11, n_periods))
    cur = x.copy()
    for i in range(n_periods):
        starts[:, i] = cur
        cur = phi @ cur
    out = np.empty((sampling.n_samples, 11))
    group = max(1, _GROUP_BYTES // (8 * 11 * (period + 1)))
    for g0 in range(0, n_periods, group):
        g1 = min(n_periods, g0 + group)
        block = prefix_states(p, index, starts[:, g0:g1])  # (period + 1, 11, g)
        for i in range(g0, g1):
            lo = i * period
            hi = min(n_steps, lo + period)
            states = block[:hi - lo + 1, :, i - g0]
            out[lo // sps:hi // sps + 1] = states[::sps]  # period is a whole number of samples
            sums.append(_sums(system, sampling, inner, index[:hi - lo], states, lo * sampling.step))
        bar.fraction(g1 / n_periods)
    return out


@register_solver("steady", periodic=True, takes_initial=False, stiff_safe=True, auto_priority=30,
                 check_size=check_period_propagators,
                 description="the periodic steady state, one stiffness period tiled to the record")
def solve_steady(model: GearDynamicsModel, sampling: Sampling, *, initial=None, progress: bool = False):
    """The periodic steady state (one stiffness period; ``simulate`` tiles it).

    The one-period map of the reduced state is x ↦ Φ x + g, with the monodromy matrix Φ and g
    from the product of the step propagators (the augmented column carries the forcing).
    The periodic orbit starts at x0 = (I − Φ)⁻¹ g; I − Φ is regular because the rigid mode
    (Floquet multiplier 1) has been projected out. One period is propagated from x0; the
    record's first sample is phase 0 of the stiffness table.

    Parameters
    ----------
    model
        The model.
    sampling
        Its time grid.
    initial
        Must be None (a steady state has no initial state).
    progress
        Show a tqdm bar on stderr.

    Returns
    -------
    q, qd : (samples_per_period, 6) one period of the steady state; info : dict (its
    ``"sums"`` entry, the quadrature sums over every step of the period, is taken out by
    ``simulate``).

    Raises
    ------
    SolverError
        If the system is parametrically unstable (a Floquet multiplier |μ| ≥ 1): there is no
        attracting steady state. Also if ``initial`` is given (a steady state has none).
    """
    if initial is not None:
        raise SolverError("the steady solver computes the periodic steady state; it takes no initial state "
                          "(use solver 'march' for a transient)")
    system = ReducedSystem(model)
    period = sampling.period_time
    with _Progress(progress, "steady", 3) as bar:
        bar.start("propagators", period)
        p, inner, index, pinfo = step_propagators(system, sampling, progress=bar.fraction)
        bar.start("monodromy", period)
        phi = chain_product(p, index)
        mono, g = phi[:10, :10], phi[:10, 10]
        mu = np.linalg.eigvals(mono)
        rho = float(np.max(np.abs(mu)))
        if not np.isfinite(rho) or rho >= 1.0 - 1e-12:
            raise SolverError(
                f"no stable periodic steady state: largest Floquet multiplier |mu| = {rho:.6g} >= 1 "
                "(parametric instability at this speed); use solver 'march' to see the growing response"
            )
        x0 = np.linalg.solve(np.eye(10) - mono, g)
        bar.start("period", period)
        nodes = prefix_states(p, index, np.concatenate([x0, [1.0]]))
        bar.fraction(1.0)
    closure = float(np.linalg.norm(nodes[-1, :10] - x0) / max(np.linalg.norm(x0), 1e-300))
    sp = sampling.samples_per_period
    out = nodes[:-1:sampling.steps_per_sample]
    time = np.arange(sp) / sampling.fs
    q, qd = system.join(out, time, 0.0, 0.0)
    # one period only: the caller tiles it (and what it derives from it) to the record
    sums = [_sums(system, sampling, inner, index, nodes, 0.0)]
    return q, qd, {"n_propagators": int(p.shape[0]), "floquet_radius": rho, "closure_residual": closure,
                   "steps": int(sampling.steps_per_period), **pinfo, "sums": sums}
