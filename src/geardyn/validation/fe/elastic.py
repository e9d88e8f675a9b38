"""Linear elasticity with scikit-fem: material laws, assembly, solve, gmsh meshes.

Plane problems use quadratic triangles (``ElementVector(ElementTriP2())``), solids quadratic
tetrahedra (``ElementVector(ElementTetP2())``). Meshes come from gmsh (its Python API) as
straight-sided linear simplices; the quadratic element is built on them, so curved
boundaries are represented by their chords (an O(h²) geometric error, which the convergence
studies include).

2D models are per unit thickness: a line load F' (N/m) gives displacements u (m); the
compliance of a face width L is u / (F' L).
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass
from typing import Literal

import numpy as np

from geardyn.errors import GeometryError, ParameterError

__all__ = ["ElasticProblem", "PLANE", "gmsh_session", "lame", "mesh_from_gmsh"]

Plane = Literal["stress", "strain"]
PLANE = ("stress", "strain")


def lame(youngs_modulus: float, poisson_ratio: float, plane: Plane | None = None) -> tuple[float, float]:
    """Lamé parameters (λ, μ) in Pa of a 3D solid (``plane=None``) or a plane model.

    Parameters
    ----------
    youngs_modulus
        E, Pa.
    poisson_ratio
        ν.
    plane
        ``"strain"`` (ε_zz = 0: the 3D λ, μ), ``"stress"`` (σ_zz = 0: λ* = 2λμ/(λ + 2μ)) or
        ``None`` (3D).

    Raises
    ------
    ParameterError
        An unknown ``plane``.
    """
    e, nu = float(youngs_modulus), float(poisson_ratio)
    mu = e / (2.0 * (1.0 + nu))
    lam = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    if plane is None or plane == "strain":
        return lam, mu
    if plane == "stress":
        return 2.0 * lam * mu / (lam + 2.0 * mu), mu
    raise ParameterError(f"plane={plane!r} must be 'stress' or 'strain'")


@contextlib.contextmanager
def gmsh_session(name: str = "geardyn", *, verbose: bool = False):
    """A gmsh model for the duration of a ``with`` block (initialises gmsh if needed).

    Parameters
    ----------
    name
        Model name.
    verbose
        Let gmsh print to the terminal.
    """
    import gmsh

    started = not gmsh.isInitialized()
    if started:
        # no SIGINT handler: gmsh's would swallow Ctrl-C in the calling program
        gmsh.initialize(interruptible=False)
    gmsh.option.setNumber("General.Terminal", 1 if verbose else 0)
    gmsh.option.setNumber("General.NumThreads", 1)
    gmsh.model.add(name)
    try:
        yield gmsh
    finally:
        gmsh.model.remove()
        if started:
            gmsh.finalize()


def mesh_from_gmsh(gmsh, dim: int):
    """The current gmsh mesh as a scikit-fem ``MeshTri`` (dim 2) or ``MeshTet`` (dim 3).

    Only nodes used by the simplices are kept (gmsh also meshes construction points).

    Parameters
    ----------
    gmsh
        The gmsh module inside :func:`gmsh_session`, with a generated mesh.
    dim
        2 or 3.
    """
    from skfem import MeshTet, MeshTri

    tags, coords, _ = gmsh.model.mesh.getNodes()
    coords = coords.reshape(-1, 3)
    etype = 2 if dim == 2 else 4
    _, nodes = gmsh.model.mesh.getElementsByType(etype)
    nodes = nodes.reshape(-1, dim + 1)
    index = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    index[tags.astype(np.int64)] = np.arange(tags.size)
    t = index[nodes.astype(np.int64)]
    used, t = np.unique(t, return_inverse=True)
    t = t.reshape(-1, dim + 1)
    p = coords[used, :dim]
    cls = MeshTri if dim == 2 else MeshTet
    return cls(np.ascontiguousarray(p.T), np.ascontiguousarray(t.T))


@dataclass
class ElasticProblem:
    """Assembled stiffness of a linear-elastic body with clamped dofs, factorised once.

    Parameters
    ----------
    mesh
        scikit-fem ``MeshTri`` or ``MeshTet``.
    youngs_modulus
        E, Pa.
    poisson_ratio
        ν.
    plane
        ``"stress"`` or ``"strain"`` for a 2D mesh, ``None`` for a 3D one.
    clamped
        Boolean function of the facet midpoints ``x`` (shape (dim, n)) selecting the clamped
        boundary facets (all displacement components zero).
    solver
        ``"direct"`` (SuperLU, any size that fits in memory) or ``"amg"`` (conjugate
        gradients preconditioned by pyamg's smoothed aggregation, for large 3D meshes).

    Raises
    ------
    ParameterError
        No clamped facet, or an unknown solver.
    """

    mesh: object
    youngs_modulus: float
    poisson_ratio: float
    plane: Plane | None
    clamped: object
    solver: Literal["direct", "amg"] = "direct"

    def __post_init__(self) -> None:
        from skfem import Basis, ElementTetP2, ElementTriP2, ElementVector, asm
        from skfem.models.elasticity import linear_elasticity

        t0 = time.perf_counter()
        dim = self.mesh.p.shape[0]
        elem = ElementVector(ElementTriP2() if dim == 2 else ElementTetP2())
        self.basis = Basis(self.mesh, elem)
        lam, mu = lame(self.youngs_modulus, self.poisson_ratio, self.plane if dim == 2 else None)
        self.K = asm(linear_elasticity(lam, mu), self.basis).tocsr()
        facets = self.mesh.facets_satisfying(self.clamped, boundaries_only=True)
        if facets.size == 0:
            raise ParameterError("no clamped boundary facet found")
        self.fixed = self.basis.get_dofs(facets).all()
        self.free = np.setdiff1d(np.arange(self.basis.N), self.fixed)
        self.assembly_time_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        A = self.K[self.free][:, self.free]
        if self.solver == "direct":
            from scipy.sparse.linalg import splu

            self._lu = splu(A.tocsc(), permc_spec="COLAMD")
        elif self.solver == "amg":
            import pyamg

            self._A = A.tocsr()
            self._ml = pyamg.smoothed_aggregation_solver(self._A, B=self._rigid_modes()[self.free], max_coarse=500)
        else:
            raise ParameterError(f"solver={self.solver!r} must be 'direct' or 'amg'")
        self.factor_time_s = time.perf_counter() - t0
        self.solve_time_s = 0.0

    @property
    def n_dofs(self) -> int:
        """Number of degrees of freedom (before clamping)."""
        return int(self.basis.N)

    def _component(self) -> np.ndarray:
        """Displacement component (0, 1[, 2]) of each dof."""
        comp = np.empty(self.basis.N, dtype=np.int64)
        for name in ("nodal_dofs", "facet_dofs", "edge_dofs", "interior_dofs"):
            arr = getattr(self.basis, name, None)
            if arr is not None and arr.size:
                for k in range(arr.shape[0]):
                    comp[arr[k]] = k % self.mesh.p.shape[0]
        return comp

    def _rigid_modes(self) -> np.ndarray:
        """Rigid-body modes interpolated on the dofs (near-null space for the AMG), (N, 3 or 6)."""
        x = self.basis.doflocs
        comp = self._component()
        dim = x.shape[0]
        zero = np.zeros_like(x[0])
        fields = [np.eye(dim)[k][:, None] + zero for k in range(dim)]
        if dim == 2:
            fields.append(np.array([-x[1], x[0]]))
        else:
            fields += [np.array([-x[1], x[0], zero]), np.array([zero, -x[2], x[1]]), np.array([x[2], zero, -x[0]])]
        idx = np.arange(self.basis.N)
        return np.column_stack([f[comp, idx] for f in fields])

    def solve(self, rhs: np.ndarray, prescribed: np.ndarray | None = None) -> np.ndarray:
        """Displacements (m) for load vectors ``rhs`` of shape (N,) or (N, k).

        Parameters
        ----------
        rhs
            Assembled load vector(s), N.
        prescribed
            Optional dof vector (N,) whose entries on the clamped dofs are imposed (m);
            default zero there.
        """
        t0 = time.perf_counter()
        rhs = np.asarray(rhs, dtype=float)
        u = np.zeros_like(rhs)
        b = rhs[self.free]
        if prescribed is not None:
            ud = np.asarray(prescribed, dtype=float)[self.fixed]
            lift = self.K[self.free][:, self.fixed] @ ud
            b = b - (lift if b.ndim == 1 else lift[:, None])
            u[self.fixed] = ud if u.ndim == 1 else ud[:, None]
        if self.solver == "direct":
            u[self.free] = self._lu.solve(b)
        else:
            cols = b.reshape(b.shape[0], -1)
            sol = np.column_stack(
                [self._ml.solve(c, tol=1e-9, accel="cg", maxiter=1000) for c in cols.T]
            )
            u[self.free] = sol.reshape(b.shape)
        self.solve_time_s += time.perf_counter() - t0
        return u

    def interpolate(self, field) -> np.ndarray:
        """Dof vector interpolating ``field(x) -> (dim, n)`` at the dof locations.

        Parameters
        ----------
        field
            Vector field of the coordinates ``x`` (dim, n), m -> m.
        """
        x = self.basis.doflocs
        return np.asarray(field(x))[self._component(), np.arange(self.basis.N)]

    def hertz_load(self, facets, centre, normal, half_width: float, force: float, *, intorder: int,
                   where: str) -> np.ndarray:
        """Load vector of a Hertzian (semi-elliptic) pressure p ∝ √(1 − (s/b)²) along −``normal``.

        s is the in-plane distance (x, y) from ``centre``, so in 3D the pressure is a strip
        along z. The vector is scaled so that its resultant along −``normal`` is ``force``.

        Parameters
        ----------
        facets
            Boundary facets that carry the pressure.
        centre
            Contact point (x, y), m.
        normal
            Outward unit normal of the flank at the contact (x, y).
        half_width
            Hertzian contact half-width b, m.
        force
            Resultant along −normal, N (per unit face width in 2D).
        intorder
            Quadrature order on the facets.
        where
            Names the contact in the error message.

        Returns
        -------
        numpy.ndarray
            (N,) load vector.

        Raises
        ------
        GeometryError
            If the pressure has no positive resultant (it missed the flank).
        """
        from skfem import FacetBasis, LinearForm, asm

        c, n, b = centre, normal, half_width
        fb = FacetBasis(self.mesh, self.basis.elem, facets=facets, intorder=intorder)

        @LinearForm
        def pressure(v, w):
            s = np.hypot(w.x[0] - c[0], w.x[1] - c[1])
            p = np.sqrt(np.clip(1.0 - (s / b) ** 2, 0.0, None))
            return -p * (n[0] * v[0] + n[1] * v[1])

        f = asm(pressure, fb)
        direction = np.zeros(self.mesh.p.shape[0])
        direction[0], direction[1] = -n[0], -n[1]
        total = self.translation(direction) @ f
        if not total > 0:
            raise GeometryError(f"the Hertz pressure at {where} missed the flank")
        return f * (force / total)

    def translation(self, direction) -> np.ndarray:
        """Dof vector of a uniform unit translation along ``direction`` (work-conjugate to
        the total force of a load vector).

        Parameters
        ----------
        direction
            Unit vector, length dim.
        """
        d = np.asarray(direction, dtype=float)
        return d[self._component()]
