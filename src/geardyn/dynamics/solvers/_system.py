"""Pieces shared by the solvers: the reduced system, initial states, Magnus propagators."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
import scipy.linalg

from geardyn.dynamics.model import GearDynamicsModel
from geardyn.dynamics.sampling import Sampling
from geardyn.errors import ParameterError

__all__ = ["ReducedSystem", "initial_state", "magnus_propagators"]

_GAUSS = (0.5 - math.sqrt(3.0) / 6.0, 0.5 + math.sqrt(3.0) / 6.0)


@dataclass(frozen=True)
class ReducedSystem:
    """The 5-DOF system in the M-orthogonal complement of the rigid mode, first-order form.

    The state is scaled, x = [z, ż/ω0, 1] (11 entries, the last one carries the constant
    forcing), so that the blocks of the state matrix are all of order ω0 and the matrix
    exponential needs few squarings.
    """

    model: GearDynamicsModel

    @cached_property
    def basis(self) -> np.ndarray:
        return self.model.reduced_basis

    @cached_property
    def mass(self) -> np.ndarray:
        t = self.basis
        return t.T @ self.model.mass_matrix @ t

    @cached_property
    def mass_inv(self) -> np.ndarray:
        return np.linalg.inv(self.mass)

    @cached_property
    def mesh_vector(self) -> np.ndarray:
        """p_r = Tᵀ p, so that Tᵀ p pᵀ T = p_r p_rᵀ."""
        return self.basis.T @ self.model.mesh_vector

    @cached_property
    def omega0(self) -> float:
        """Velocity scale: the highest undamped natural angular frequency at k̄, rad/s."""
        t = self.basis
        k = t.T @ self.model.stiffness_matrix(self.model.mean_stiffness) @ t
        w2 = scipy.linalg.eigvalsh(k, self.mass)
        return float(math.sqrt(max(w2[-1], 1e-300)))

    @cached_property
    def parts(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A_s, A_k, A_c): A(t) = A_s + k(t) A_k + c(t) A_c in the scaled 11-state."""
        t, w0, minv = self.basis, self.omega0, self.mass_inv
        ks = t.T @ self.model.structural_stiffness @ t
        cs = t.T @ self.model.structural_damping @ t
        pp = np.outer(self.mesh_vector, self.mesh_vector)
        fr = t.T @ self.model.forcing
        a_s = np.zeros((11, 11))
        a_s[:5, 5:10] = w0 * np.eye(5)
        a_s[5:10, :5] = -minv @ ks / w0
        a_s[5:10, 5:10] = -minv @ cs
        a_s[5:10, 10] = minv @ fr / w0
        a_k = np.zeros((11, 11))
        a_k[5:10, :5] = -minv @ pp / w0
        a_c = np.zeros((11, 11))
        a_c[5:10, 5:10] = -minv @ pp
        return a_s, a_k, a_c

    def split(self, q: np.ndarray, qd: np.ndarray) -> tuple[float, float, np.ndarray]:
        """q̃, q̃̇ (6,) → rigid amplitude a, ȧ and the scaled 11-state."""
        v, m, t = self.model.rigid_mode, self.model.mass_matrix, self.basis
        vmv = v @ m @ v
        a, ad = (v @ m @ q) / vmv, (v @ m @ qd) / vmv
        z, zd = t.T @ (q - a * v), t.T @ (qd - ad * v)
        return a, ad, np.concatenate([z, zd / self.omega0, [1.0]])

    def join(self, states: np.ndarray, time: np.ndarray, a: float, ad: float) -> tuple[np.ndarray, np.ndarray]:
        """Scaled states (n, 11) → q̃, q̃̇ (n, 6), adding the free rigid motion a + ȧ t."""
        t, v = self.basis, self.model.rigid_mode
        q = states[:, :5] @ t.T + np.outer(a + ad * time, v)
        qd = (states[:, 5:10] * self.omega0) @ t.T + np.outer(np.full_like(time, ad), v)
        return q, qd


def initial_state(model: GearDynamicsModel, initial: Any) -> tuple[np.ndarray, np.ndarray]:
    """q̃(0), q̃̇(0) (6,) from ``"static"`` (static deflection at k(0), at rest), ``"zero"``
    or a pair of 6-vectors (deviation coordinates, m and rad, m/s and rad/s)."""
    if isinstance(initial, str):
        if initial == "static":
            return model.static_deflection(float(model.mesh_stiffness_at(0.0))), np.zeros(6)
        if initial == "zero":
            return np.zeros(6), np.zeros(6)
        raise ParameterError(f"initial={initial!r} must be 'static', 'zero' or a pair (q0, qd0) of 6-vectors")
    try:
        q0, qd0 = (np.asarray(x, dtype=float) for x in initial)
    except (TypeError, ValueError):
        raise ParameterError("initial must be 'static', 'zero' or a pair (q0, qd0) of 6-vectors") from None
    if q0.shape != (6,) or qd0.shape != (6,) or not (np.all(np.isfinite(q0)) and np.all(np.isfinite(qd0))):
        raise ParameterError(f"initial state must be two finite 6-vectors, got shapes {q0.shape}, {qd0.shape}")
    return q0, qd0


_EXPM_CHUNK = 1 << 14  # exponentials per compiled call: bounds the exponent stack, feeds progress


def magnus_propagators(system: ReducedSystem, sampling: Sampling, *, n_steps: int | None = None,
                       progress=None) -> tuple[np.ndarray, np.ndarray]:
    """Step propagators of one stiffness period by the 4th-order Magnus method.

    For the step [t_j, t_j + h] with A_i = A(t_j + c_i h) at the two Gauss points,
    Ω = h/2 (A_1 + A_2) + (√3/12) h² [A_2, A_1] and P_j = exp(Ω). A(t) only depends on the
    phase within the table period, so one period's propagators serve for every period.
    Mesh cycles whose table segments agree to 1e-12 relative (the healthy cycles of a pitted
    table) reuse one cycle's propagators; within the distinct cycles, steps whose Gauss-point
    stiffness and damping agree to 12 significant digits (flat stretches) share one
    exponential. Both merges change k by at most 1e-12 relative.

    Parameters
    ----------
    n_steps
        Only the first ``n_steps`` steps are needed (a record shorter than a period): when
        fewer than a period, only their propagators are built and ``index`` has that length.
    progress
        Optional callable taking the fraction (0..1] of the exponentials done so far.

    Returns
    -------
    P : (n_unique, 11, 11) propagators in the scaled state.
    index : (steps_per_period,) int64, step j of a period uses P[index[j]] (or (n_steps,)).
    """
    model = system.model
    n = sampling.steps_per_period
    n_cycles = model.n_mesh_cycles
    per_cycle = n // n_cycles
    h = sampling.step
    dphi = model.stiffness_period / n
    # representative of each mesh cycle: the first earlier cycle with the same table segment
    # (including the next node, which the interpolation in the segment's last interval uses)
    if n_steps is not None and n_steps < n:
        # a record shorter than one period: just its own steps (no cycle reuse needed)
        k, c = _gauss_point_mesh(model, np.arange(n_steps, dtype=float), dphi)
        first, index = _unique_steps(model, k, c)
        return _exponentials(system, k[first], c[first], h, progress), np.ascontiguousarray(index, dtype=np.int64)
    seg = model.stiffness.reshape(n_cycles, -1)
    seg = np.concatenate([seg, np.roll(seg, -1, axis=0)[:, :1]], axis=1)
    rep = np.arange(n_cycles)
    reps: list[int] = []
    for cyc in range(n_cycles):
        for r in reps:
            if np.allclose(seg[cyc], seg[r], rtol=1e-12, atol=0.0):
                rep[cyc] = r
                break
        else:
            reps.append(cyc)
    # Gauss-point pinion angles of the representative cycles' steps (Ω t_j = j·dphi exactly)
    j = (np.asarray(reps)[:, None] * per_cycle + np.arange(per_cycle)[None, :]).ravel().astype(float)
    k, c = _gauss_point_mesh(model, j, dphi)
    first, inverse = _unique_steps(model, k, c)
    inverse = inverse.reshape(len(reps), per_cycle)
    slot = {r: i for i, r in enumerate(reps)}
    index = inverse[[slot[int(r)] for r in rep]].reshape(-1)
    return _exponentials(system, k[first], c[first], h, progress), np.ascontiguousarray(index, dtype=np.int64)


def _gauss_point_mesh(model: GearDynamicsModel, j: np.ndarray, dphi: float) -> tuple[np.ndarray, np.ndarray]:
    """k and c at the two Gauss points of steps j (pinion angle Ω t_j = j·dphi exactly)."""
    k = np.stack([model.mesh_stiffness_at((j + g) * dphi) for g in _GAUSS], axis=1)
    return k, model.mesh_damping_at(k)


def unique_rows(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(index of the first of each distinct row, inverse) of a 2-D array.

    Rows are compared as raw bytes: equality is all that matters, and a 1-D sort is ~6x
    faster than ``np.unique(axis=0)``.
    """
    rows = np.ascontiguousarray(a).view(np.dtype((np.void, a.dtype.itemsize * a.shape[1]))).ravel()
    _, first, inverse = np.unique(rows, return_index=True, return_inverse=True)
    return first, inverse


def _unique_steps(model: GearDynamicsModel, k: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Steps whose Gauss-point (k, c) agree to 12 significant digits: (first of each, inverse)."""
    key = np.round(np.concatenate([k / model.mean_stiffness, c / max(model.mean_mesh_damping, 1e-300)], axis=1), 12)
    return unique_rows(key)


def _exponentials(system: ReducedSystem, k: np.ndarray, c: np.ndarray, h: float, progress) -> np.ndarray:
    """exp(Ω_j) of the Magnus-4 exponents for the steps' Gauss-point (k, c), in chunks."""
    from geardyn.dynamics.solvers._kernels import expm_batch, magnus4_exponents  # numba, compiled on first use

    a_s, a_k, a_c = system.parts
    m = k.shape[0]
    p = np.empty((m, 11, 11))
    for start in range(0, m, _EXPM_CHUNK):
        stop = min(m, start + _EXPM_CHUNK)
        omega = magnus4_exponents(a_s, a_k, a_c, np.ascontiguousarray(k[start:stop]),
                                  np.ascontiguousarray(c[start:stop]), h)
        p[start:stop] = expm_batch(omega)
        if progress is not None:
            progress(stop / m)
    return p
