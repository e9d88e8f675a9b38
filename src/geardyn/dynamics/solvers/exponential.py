"""Fast solvers: Magnus time-marching (``march``) and the periodic steady state (``steady``).

Both step on the integration grid of :class:`~geardyn.dynamics.sampling.Sampling` with the
4th-order Magnus propagators of :func:`~geardyn.dynamics.solvers._system.magnus_propagators`
in the 5-DOF reduced, scaled, forcing-augmented state (11 entries). Because the model is
linear with coefficients periodic in the table period, one period of propagators serves the
whole record, and the exponentials are the only expensive part.

Adding nonlinear contact later (contact loss, backlash)
--------------------------------------------------------
With backlash b the mesh force becomes F = k(t) g(δ) + c(t) δ̇ [contact], with the dead zone
g(δ) = δ − (b/2) sign(δ) for |δ| > b/2, else 0. The system is then piecewise linear: in each
contact state (drive-side contact, separated, back-side contact) it is this module's linear
system with k, c replaced by 0 when separated and a constant offset force ±k b/2 added to the
augmented forcing column. The plan: (1) precompute one propagator set per contact state on
the same period grid (same deduplication); (2) in the compiled loop, after each step evaluate
δ = p_rᵀ z; when it crosses ±b/2, locate the crossing time inside the step by a cubic Hermite
root from the step's end states and velocities, take the partial steps with exponentials of
the shortened step computed in the loop (``expm_batch`` on one matrix), and continue with the
new state's propagators; (3) replace ``steady`` by shooting on the one-period map (Newton on
x0, Jacobian = the switched system's monodromy), since superposition no longer holds.
"""

from __future__ import annotations

import sys

import numpy as np

from geardyn.dynamics.model import GearDynamicsModel
from geardyn.dynamics.sampling import Sampling, check_march_propagators, check_period_propagators
from geardyn.dynamics.solvers.registry import register_solver
from geardyn.dynamics.solvers._system import ReducedSystem, initial_state, magnus_propagators, unique_rows
from geardyn.errors import SolverError

__all__ = ["solve_march", "solve_steady"]


def _chain(chain_product, p: np.ndarray, steps: np.ndarray, progress) -> np.ndarray:
    """P[steps[-1]] ⋯ P[steps[0]] in compiled chunks (progress after each)."""
    phi = None
    n = steps.shape[0]
    for start in range(0, n, _PRODUCT_CHUNK):
        part = chain_product(p, np.ascontiguousarray(steps[start:start + _PRODUCT_CHUNK], dtype=np.int64))
        phi = part if phi is None else part @ phi
        progress(min(start + _PRODUCT_CHUNK, n) / n)
    return phi

_CHUNK = 1 << 16  # output samples per compiled call: keeps the progress bar alive
_PRODUCT_CHUNK = 1 << 16  # steps per compiled monodromy product call, likewise


class _Progress:
    """A tqdm bar on stderr in simulated seconds, through the phases of a solve.

    Each phase (propagators, monodromy product, stepping) covers a span of simulated time and
    the bar shows how much of it is done, e.g. ``steady 2/3 monodromy: 40%|... 0.024/0.06 s``.
    """

    def __init__(self, enabled: bool, name: str, n_phases: int):
        from tqdm import tqdm

        self.name, self.n_phases, self.phase = name, n_phases, 0
        self.bar = tqdm(total=1.0, disable=not enabled, file=sys.stderr, leave=False, unit="s",
                        bar_format="{desc}{percentage:3.0f}%|{bar}| {n:.4g}/{total:.4g} s "
                        "simulated [{elapsed}<{remaining}]")
        self.span = 1.0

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


def _march(p: np.ndarray, index: np.ndarray, x: np.ndarray, n: int, steps_per_sample: int, bar) -> np.ndarray:
    """n output states from x (updated in place) with the compiled stepper, in chunks."""
    from geardyn.dynamics.solvers._kernels import march_chunk  # numba: compiled on first use

    out = np.empty((n, 11))
    j = 0
    for start in range(0, n, _CHUNK):
        m = min(_CHUNK, n - start)
        j = march_chunk(p, index, x, j, m, steps_per_sample, out[start:start + m])
        bar.fraction((start + m) / n)
    return out


@register_solver("march", takes_initial=True, stiff_safe=True, auto_priority=20,
                 check_size=check_march_propagators,
                 description="transient from an initial state (default: the static deflection), exponential steps")
def solve_march(model: GearDynamicsModel, sampling: Sampling, *, initial="static", progress: bool = False):
    """Time-march from an initial state with Magnus-4 steps (transients included).

    Parameters
    ----------
    model, sampling
        The model and its time grid.
    initial
        ``"static"`` (static deflection at k(0), at rest), ``"zero"`` or a pair of 6-vectors
        (q̃0 in m/rad, q̃̇0 in m/s, rad/s).
    progress
        Show a tqdm bar on stderr.

    Returns
    -------
    q, qd : (n_samples, 6) deviation displacements and velocities; info : dict.
    """
    system = ReducedSystem(model)
    q0, qd0 = initial_state(model, initial)
    a, ad, x = system.split(q0, qd0)
    n = sampling.n_samples
    with _Progress(progress, "march", 2) as bar:
        # a record shorter than one stiffness period only needs its own steps' propagators
        n_steps = n * sampling.steps_per_sample
        bar.start("propagators", min(n_steps, sampling.steps_per_period) * sampling.step)
        p, index = magnus_propagators(system, sampling, n_steps=n_steps, progress=bar.fraction)
        bar.start("stepping", sampling.duration)
        out = _march(p, index, x, n, sampling.steps_per_sample, bar)
    if not np.all(np.isfinite(out)):
        raise SolverError("march produced non-finite states (the step is too long for this parameter set)")
    time = np.arange(n) / sampling.fs
    q, qd = system.join(out, time, a, ad)
    return q, qd, {"n_propagators": int(p.shape[0]), "steps": int(n * sampling.steps_per_sample)}


@register_solver("steady", periodic=True, takes_initial=False, stiff_safe=True, auto_priority=30,
                 check_size=check_period_propagators,
                 description="the periodic steady state, one stiffness period tiled to the record")
def solve_steady(model: GearDynamicsModel, sampling: Sampling, *, initial=None, progress: bool = False):
    """The periodic steady state, tiled to the record length.

    The one-period map of the reduced state is x ↦ Φ x + g, with the monodromy matrix Φ and g
    from the product of the step propagators (the augmented column carries the forcing).
    The periodic orbit starts at x0 = (I − Φ)⁻¹ g; I − Φ is regular because the rigid mode
    (Floquet multiplier 1) has been projected out. One period is propagated from x0 and
    repeated; the record's first sample is phase 0 of the stiffness table.

    Returns
    -------
    q, qd : (samples_per_period, 6) one period of the steady state (``info["periodic"]``).

    Raises
    ------
    SolverError
        If the system is parametrically unstable (a Floquet multiplier |μ| ≥ 1): there is no
        attracting steady state. Also if ``initial`` is given (a steady state has none).
    """
    if initial is not None:
        raise SolverError("the steady solver computes the periodic steady state; it takes no initial state "
                          "(use solver 'march' for a transient)")
    from geardyn.dynamics.solvers._kernels import chain_product

    system = ReducedSystem(model)
    period = sampling.period_time
    with _Progress(progress, "steady", 3) as bar:
        bar.start("propagators", period)
        p, index = magnus_propagators(system, sampling, progress=bar.fraction)
        # Mesh cycles with identical step sequences (the healthy ones of a pitted table) have
        # identical one-cycle products: multiply each distinct cycle once, then chain the cycles.
        bar.start("monodromy", period)
        cycles = index.reshape(model.n_mesh_cycles, -1)
        first, which = unique_rows(cycles)
        per_cycle = []
        for done, i in enumerate(first):
            per_cycle.append(_chain(chain_product, p, cycles[i], lambda f, d=done: bar.fraction((d + f) / len(first))))
        phi = chain_product(np.stack(per_cycle), np.ascontiguousarray(which.reshape(-1), dtype=np.int64))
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
        sp = sampling.samples_per_period
        x = np.concatenate([x0, [1.0]])
        out = _march(p, index, x, sp, sampling.steps_per_sample, bar)
    closure = float(np.linalg.norm(x[:10] - x0) / max(np.linalg.norm(x0), 1e-300))
    time = np.arange(sp) / sampling.fs
    q, qd = system.join(out, time, 0.0, 0.0)
    # one period only: the caller tiles it (and what it derives from it) to the record
    return q, qd, {"n_propagators": int(p.shape[0]), "floquet_radius": rho, "closure_residual": closure,
                   "steps": int(sampling.steps_per_period), "periodic": True}
