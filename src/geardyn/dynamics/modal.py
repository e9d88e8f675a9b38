"""Modal analysis of the 6-DOF model at the mean mesh stiffness.

Undamped natural frequencies and mass-normalised mode shapes come from the generalised
eigenproblem K̄ φ = ω² M φ (K̄ = K_s + k̄ ppᵀ); the zero-frequency rigid rotation of the drive
line is removed by working in the 5-DOF M-orthogonal complement of v. Damping ratios come
from the complex eigenvalues λ of the first-order state matrix of the damped reduced system:
the two eigenvalues λa, λb that belong to a mode give ω = sqrt(λa λb) and
ζ = −(λa + λb) / (2 sqrt(λa λb)), which is −Re λ/|λ| for a complex-conjugate pair and still
meaningful for an overdamped mode (two real eigenvalues, ζ > 1).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from geardyn.dynamics.dofs import DOF_NAMES
from geardyn.errors import GeardynWarning, SolverError

if TYPE_CHECKING:  # annotations only: the model offers its modes (GearDynamicsModel.modal) from here
    from geardyn.dynamics.model import GearDynamicsModel

__all__ = ["eigh_generalized", "ModalResult", "modal_analysis", "state_matrix"]


def eigh_generalized(k: np.ndarray, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenpairs of K φ = ω² M φ (K symmetric, M symmetric positive definite), ω² ascending,
    with φᵀ M φ = I.

    By the Cholesky factor M = L Lᵀ: L⁻¹ K L⁻ᵀ y = ω² y, φ = L⁻ᵀ y. numpy only: importing
    scipy.linalg costs ~0.4 s of every start-up (it pulls in numpy.f2py).

    Parameters
    ----------
    k, m
        (n, n) stiffness and mass matrices (any consistent units).

    Returns
    -------
    w2 : (n,) eigenvalues ω², ascending; phi : (n, n) M-orthonormal eigenvectors (columns).
    """
    lower = np.linalg.cholesky(m)
    inv = np.linalg.inv(lower)
    w2, y = np.linalg.eigh(inv @ k @ inv.T)
    return w2, inv.T @ y


def state_matrix(m: np.ndarray, c: np.ndarray, k: np.ndarray) -> np.ndarray:
    """A = [[0, I], [−M⁻¹K, −M⁻¹C]] for ẋ = A x with x = [q, q̇] (1/s).

    Parameters
    ----------
    m, c, k
        (n, n) mass (kg, kg m²), damping (N s/m, N m s/rad) and stiffness (N/m, N m/rad)
        matrices.

    Returns
    -------
    numpy.ndarray
        (2n, 2n) state matrix.
    """
    n = m.shape[0]
    minv = np.linalg.inv(m)
    return np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ k, -minv @ c]])


@dataclass(frozen=True, eq=False)
class ModalResult:
    """Modes of the model at the mean mesh stiffness.

    Attributes
    ----------
    natural_frequencies
        Undamped natural frequencies of the 5 elastic modes, Hz, ascending.
    mode_shapes
        (6, 5) mass-normalised mode shapes (columns), in the DOF order of ``DOF_NAMES``
        (m and rad per sqrt(kg) / sqrt(kg m²)).
    damping_ratios
        (5,) modal damping ratios ζ from the state-matrix eigenvalues (> 1: overdamped).
    damped_natural_frequencies
        (5,) sqrt(λa λb)/2π of the eigenvalue pair assigned to each mode, Hz.
    eigenvalues
        (10,) complex eigenvalues of the reduced state matrix, 1/s, sorted by |λ|.
    n_teeth_pinion
        z1 (n·f_mesh = n z1 rpm/60).
    mean_stiffness
        The mesh stiffness linearised at, N/m.
    energy_shares
        (6, 5) share of each DOF in each mode's kinetic energy, M_jj φ_jm² (columns sum to 1
        for the mass-normalised shapes of a diagonal M).
    """

    natural_frequencies: np.ndarray
    mode_shapes: np.ndarray = field(repr=False)
    damping_ratios: np.ndarray
    damped_natural_frequencies: np.ndarray = field(repr=False)
    eigenvalues: np.ndarray = field(repr=False)
    n_teeth_pinion: int
    mean_stiffness: float
    energy_shares: np.ndarray = field(repr=False, default=None)

    def __post_init__(self) -> None:
        for name in ("natural_frequencies", "mode_shapes", "damping_ratios", "damped_natural_frequencies", "eigenvalues",
                     "energy_shares"):
            arr = getattr(self, name)
            if isinstance(arr, np.ndarray):
                arr.setflags(write=False)

    @property
    def overdamped(self) -> np.ndarray:
        """(5,) bool: ζ ≥ 1, a mode that decays without oscillating, hence no resonance."""
        return np.asarray(self.damping_ratios) >= 1.0

    @property
    def max_abs_eigenvalue(self) -> float:
        """max |λ| of the state matrix, 1/s (sets an explicit method's stable step)."""
        return float(np.max(np.abs(self.eigenvalues)))

    def critical_speeds(self, harmonics=(1, 2, 3, 4)) -> list[dict]:
        """Pinion speeds at which n·f_mesh meets a natural frequency: rpm = 60 f_n/(n z1).

        Returns one record per (mode, harmonic) with keys ``mode`` (1-based),
        ``natural_frequency_Hz``, ``harmonic``, ``rpm``.
        """
        out = []
        for i, fn in enumerate(self.natural_frequencies):
            for n in harmonics:
                out.append({"mode": i + 1, "natural_frequency_Hz": float(fn), "harmonic": int(n),
                            "rpm": float(60.0 * fn / (n * self.n_teeth_pinion))})
        return out

    def to_dict(self) -> dict:
        """JSON-ready summary (the modal part of ``geardyn modes --json``, docs/json.md).

        Returns
        -------
        dict
            ``natural_frequencies_Hz``, ``damping_ratios``, ``overdamped`` (1-based numbers
            of the modes with ζ ≥ 1), ``mode_shapes`` and ``energy_shares`` (per DOF name, one
            value per mode), ``max_abs_eigenvalue_per_s``, ``k_mean_N_per_m`` (the stiffness
            linearised at) and ``critical_speeds``.
        """
        shares = self.energy_shares
        return {
            "natural_frequencies_Hz": [float(x) for x in self.natural_frequencies],
            "damping_ratios": [float(x) for x in self.damping_ratios],
            "overdamped": [i + 1 for i in np.flatnonzero(self.overdamped).tolist()],  # 1-based modes
            "mode_shapes": {name: [float(x) for x in row] for name, row in zip(DOF_NAMES, self.mode_shapes)},
            "energy_shares": None if shares is None
            else {name: [float(x) for x in row] for name, row in zip(DOF_NAMES, shares)},
            "max_abs_eigenvalue_per_s": self.max_abs_eigenvalue,
            "k_mean_N_per_m": self.mean_stiffness,
            "critical_speeds": self.critical_speeds(),
        }


def modal_analysis(model: GearDynamicsModel, *, stiffness: float | None = None) -> ModalResult:
    """Natural frequencies, mode shapes and damping ratios at a constant mesh stiffness.

    Parameters
    ----------
    model
        The 6-DOF model.
    stiffness
        Mesh stiffness to linearise at, N/m; default the table mean k̄. The mesh damping is
        the model's c for that stiffness.

    Raises
    ------
    SolverError
        If the eigen-solver fails (parameters spanning too many orders of magnitude).

    Warns
    -----
    GeardynWarning
        When a damping ratio overflows (infinite: the damping dominates the mode).
    """
    k = model.mean_stiffness if stiffness is None else float(stiffness)
    c = float(model.mesh_damping_at(k))
    t = model.reduced_basis
    m_r = t.T @ model.mass_matrix @ t
    k_r = t.T @ model.stiffness_matrix(k) @ t
    c_r = t.T @ model.damping_matrix(c) @ t
    try:
        w2, phi_r = eigh_generalized(k_r, m_r)  # phi_rᵀ m_r phi_r = I
        lam, vec = np.linalg.eig(state_matrix(m_r, c_r, k_r))
    except (np.linalg.LinAlgError, ValueError) as exc:  # ValueError: non-finite matrices
        raise SolverError(
            f"modal analysis failed ({exc}): masses, inertias and stiffnesses span too many orders "
            "of magnitude for the eigen-solver; check the [dynamics] values"
        ) from None
    w2 = np.clip(w2, 0.0, None)
    freqs = np.sqrt(w2) / (2 * math.pi)
    shapes = t @ phi_r
    # normalise the sign: largest component positive, for reproducible output
    idx = np.argmax(np.abs(shapes), axis=0)
    shapes = shapes * np.sign(shapes[idx, np.arange(shapes.shape[1])])

    order = np.argsort(np.abs(lam))
    lam, vec = lam[order], vec[:, order]
    # modal participation of each state eigenvector (displacement part) in each undamped mode
    disp = vec[:5]
    part = np.abs(phi_r.T @ m_r @ disp)
    part = part / np.maximum(np.linalg.norm(part, axis=0, keepdims=True), 1e-300)
    zeta = np.empty(5)
    wd = np.empty(5)
    free = set(range(lam.size))
    # assign eigenvalue pairs to modes, most clearly identified first
    for i in np.argsort(-np.max(part, axis=1)):
        cand = sorted(free, key=lambda j: -part[i, j])[:2]
        free.difference_update(cand)
        la, lb = lam[cand[0]], lam[cand[1]]
        prod = (la * lb).real
        wn = math.sqrt(max(prod, 0.0))
        zeta[i] = -(la + lb).real / (2 * wn) if wn > 0 else math.inf
        wd[i] = wn / (2 * math.pi)
    overflow = [i + 1 for i in range(5) if not math.isfinite(zeta[i])]
    if overflow:
        # wn = 0 to round-off: a mode of almost zero frequency, or two pure decays
        warnings.warn(
            f"damping ratio of mode(s) {', '.join(map(str, overflow))} overflows (the eigenvalue pair gives "
            "a natural frequency of 0 to round-off: a nearly free mode, or damping that turns it into two "
            "pure decays); reported as infinite (null in JSON)",
            GeardynWarning,
            stacklevel=2,
        )
    return ModalResult(
        natural_frequencies=freqs,
        mode_shapes=shapes,
        damping_ratios=zeta,
        damped_natural_frequencies=wd,
        eigenvalues=lam,
        n_teeth_pinion=model.n_teeth_pinion,
        mean_stiffness=k,
        # share of modal kinetic energy per DOF: M_jj φ_j² sums to 1 for mass-normalised shapes
        energy_shares=np.diag(model.mass_matrix)[:, None] * shapes**2,
    )
