"""Global sensitivity with SALib: Sobol indices (Saltelli sampling) and Morris screening.

The samples are drawn by SALib, evaluated as one sweep (:mod:`geardyn.sweeps`: any executor,
resumable store) and analysed by SALib:

* **Sobol** (``method="sobol"``): first-order S1 and total-order ST indices with bootstrap
  confidence intervals (``*_conf``: half-width of the 95 % interval), from
  N (2D + 2) runs with second-order indices (D parameters; N = 512, D = 6: 7,168 runs) or
  N (D + 2) without (Saltelli 2002; Jansen 1999 estimators as in SALib);
* **Morris** (``method="morris"``): μ* (mean absolute elementary effect, with its
  bootstrap confidence) and σ from r (D + 1) runs of r trajectories (Morris 1991,
  Campolongo et al. 2007).

Parameters of the gear studies (:func:`gear_problem`): the local study's four (ε_α, pit depth,
radius, roll angle of the centres) plus pinion speed and input torque, each over a range
(SI units). The model is linear in the input torque (the forcing is proportional to it and
nothing else depends on it), so amplitude responses are proportional to it and normalised
ones (kurtosis, FM4, NA4, SER) do not depend on it at all: their torque indices must vanish.

References
----------
Saltelli, A. (2002). Making best use of model evaluations to compute sensitivity indices.
Comput. Phys. Commun. 145(2), 280–297. doi:10.1016/S0010-4655(02)00280-1
Morris, M. D. (1991). Factorial sampling plans for preliminary computational experiments.
Technometrics 33(2), 161–174. doi:10.1080/00401706.1991.10484804
Herman, J., Usher, W. (2017). SALib: An open-source Python library for sensitivity analysis.
J. Open Source Softw. 2(9), 97. doi:10.21105/joss.00097
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from geardyn.errors import ParameterError

__all__ = ["GlobalSensitivity", "gear_problem", "global_sensitivity", "ishigami_problem"]


def gear_problem(config, *, severity: float = 0.5, n_pits: int = 4, rpm=(500.0, 3000.0),
                 torque=(10.0, 30.0), spread: float = 0.2, foundation: bool | None = None) -> dict[str, Any]:
    """Parameter ranges of a gear study around the base values of ``config``.

    Parameters
    ----------
    config
        A :class:`geardyn.presets.Config`.
    severity
        Base damage of the pit row (the local study's reading), 0 < s < 1.
    n_pits
        Pits in the row.
    rpm
        Pinion speed range, rpm.
    torque
        Input torque range, N m.
    spread
        Relative half-width of the geometric parameters' ranges around their base values
        (ε_α is limited to its valid range).
    foundation
        The fillet-foundation term on or off in every run; None (default): the
        configuration's ``[stiffness] foundation``, else on.

    Returns
    -------
    dict
        ``names``, ``bounds`` (SI) and ``fixed`` (parameters common to every run).
    """
    from geardyn.dynamics.cases import contact_ratio_limits, row_defaults

    pair = config.pair
    base = row_defaults(pair, severity, n_pits=n_pits)
    lim = contact_ratio_limits(pair)
    eps = pair.contact_ratio
    eps_bounds = [max(eps * (1 - spread), lim["min"] * (1 + 1e-9)), min(eps * (1 + spread), lim["max"] * (1 - 1e-9))]
    bounds = {
        "contact_ratio": eps_bounds,
        "pit_depth": [base["pit_depth"] * (1 - spread), base["pit_depth"] * (1 + spread)],
        "pit_radius": [base["pit_radius"] * (1 - spread), base["pit_radius"] * (1 + spread)],
        "pit_roll": [base["pit_roll"] * (1 - spread), base["pit_roll"] * (1 + spread)],
        "speed": [rpm[0] * math.pi / 30, rpm[1] * math.pi / 30],
        "input_torque": [float(torque[0]), float(torque[1])],
    }
    fixed = {"config": config.text, "severity": severity, "n_pits": n_pits}
    if foundation is not None:
        fixed["foundation"] = bool(foundation)
    return {"names": list(bounds), "bounds": list(bounds.values()), "fixed": fixed}



def ishigami_problem() -> dict[str, Any]:
    """The Ishigami function's problem (x1..x3 uniform on [−π, π]), for end-to-end tests."""
    return {"names": ["x1", "x2", "x3"], "bounds": [[-math.pi, math.pi]] * 3, "fixed": {}}


@dataclass(frozen=True, eq=False)  # holds arrays: identity, not a generated ==
class GlobalSensitivity:
    """Indices of a global study.

    Parameters
    ----------
    method
        ``"sobol"`` or ``"morris"``.
    names
        Parameter names.
    indices
        Response -> {index name -> list per parameter}: ``S1``, ``S1_conf``, ``ST``,
        ``ST_conf`` (Sobol) or ``mu_star``, ``mu_star_conf``, ``sigma`` (Morris).
    samples
        (n_runs, D) the parameter samples (SI).
    outputs
        Response -> (n_runs,) values.
    summary
        The sweep's counts and times.
    """

    method: str
    names: list
    indices: dict
    samples: np.ndarray = field(repr=False)
    outputs: dict = field(repr=False)
    summary: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready: method, names, indices, n_runs."""
        return {"method": self.method, "names": self.names, "n_runs": int(self.samples.shape[0]),
                "indices": self.indices}

    def to_json(self) -> dict:
        """Deprecated name of :meth:`to_dict` (every result's JSON-ready form is ``to_dict``)."""
        import warnings

        warnings.warn("GlobalSensitivity.to_json() is now to_dict()", DeprecationWarning, stacklevel=2)
        return self.to_dict()


def global_sensitivity(problem: Mapping[str, Any], *, kind: str = "gear", method: str = "sobol", n: int = 512,
                       responses: Sequence[str] | None = None, seed: int = 0, second_order: bool = True,
                       num_levels: int = 4, executor: str = "processes", workers: int | None = None,
                       scheduler: str | None = None, out=None, resume: bool = False,
                       progress: bool = False) -> GlobalSensitivity:
    """Sample, evaluate through the sweep machinery, and analyse with SALib.

    Parameters
    ----------
    problem
        ``names``, ``bounds`` (SI) and ``fixed`` (:func:`gear_problem`, :func:`ishigami_problem`).
    kind
        The sweep evaluator (``"gear"``, ``"ishigami"``, ``"module:function"``).
    method
        ``"sobol"`` (Saltelli sampling) or ``"morris"``.
    n
        Sobol base sample size N (a power of 2), or the number of Morris trajectories r.
    responses
        Responses to analyse (default: every float the evaluator returns).
    seed
        Seed of the sampler (and of the bootstrap confidence intervals).
    second_order
        Sobol: also second-order indices (N (2D + 2) runs instead of N (D + 2)).
    num_levels
        Morris grid levels.
    executor, workers, scheduler, out, resume, progress
        See :func:`geardyn.sweeps.run_sweep`.

    Returns
    -------
    GlobalSensitivity

    Raises
    ------
    ParameterError
        Unknown method, bad n, or a run that failed (the indices need every run).
    """
    from geardyn.sweeps import SweepSpec, run_sweep

    names = list(problem["names"])
    salib_problem = {"num_vars": len(names), "names": names, "bounds": [list(b) for b in problem["bounds"]]}
    if isinstance(n, bool) or not isinstance(n, int) or n < 2:
        raise ParameterError(f"n={n!r} must be an integer >= 2")
    if method == "sobol":
        from SALib.sample import sobol as sampler

        X = sampler.sample(salib_problem, n, calc_second_order=second_order, seed=seed)
    elif method == "morris":
        from SALib.sample import morris as sampler

        X = sampler.sample(salib_problem, n, num_levels=num_levels, seed=seed)
    else:
        raise ParameterError(f"method={method!r} must be 'sobol' or 'morris'")
    samples = tuple({**{k: float(v) for k, v in zip(names, row)}, "_coords": {"sample": i}} for i, row in enumerate(X))
    # One submission per Sobol group (A, AB_i, BA_i, B: consecutive rows of SALib's sample)
    # or Morris trajectory: its runs differ in one parameter at a time, so those that change
    # only speed or torque reuse the worker's cached stiffness table (and the ε_α geometry).
    group = (2 * len(names) + 2 if second_order else len(names) + 2) if method == "sobol" else len(names) + 1
    spec = SweepSpec(kind=kind, fixed=dict(problem.get("fixed", {})), samples=samples,
                     source=f"{method} study", batch_size=group if kind == "gear" else 64, flush_every=1024)
    result = run_sweep(spec, out=out, executor=executor, workers=workers, scheduler=scheduler, resume=resume,
                       progress=progress)
    ds = result.dataset
    failed = int((ds["error"] != "").sum())
    if failed:
        first = str(ds["error"].values[ds["error"].values != ""][0])
        raise ParameterError(f"{failed} of {len(X)} runs failed (first: {first}); the indices need every run")
    order = np.argsort(ds["sample"].values.astype(int))
    skip = {"wall_time_s"}
    names_out = [v for v in ds.data_vars if ds[v].dtype.kind == "f" and v not in skip]
    if responses is not None:
        names_out = [r for r in responses if r in names_out]
    outputs = {r: ds[r].values[order] for r in names_out}
    indices: dict[str, dict[str, list]] = {}
    for r, Y in outputs.items():
        if not np.all(np.isfinite(Y)) or float(np.ptp(Y)) == 0.0:
            continue  # undefined (NaN) or constant responses have no indices
        if method == "sobol":
            from SALib.analyze import sobol

            # SALib seeds its bootstrap only for a truthy seed (`if seed:`): seed 0 would give
            # intervals that change from run to run, so pass a nonzero seed derived from it
            boot = int(np.random.SeedSequence(seed).generate_state(1)[0]) or 1
            res = sobol.analyze(salib_problem, Y, calc_second_order=second_order, seed=boot)
            keys = ("S1", "S1_conf", "ST", "ST_conf")
        else:
            from SALib.analyze import morris

            res = morris.analyze(salib_problem, X, Y, num_levels=num_levels, seed=seed)
            keys = ("mu_star", "mu_star_conf", "sigma", "mu")
        indices[r] = {k: [float(v) for v in np.asarray(res[k])] for k in keys}
    return GlobalSensitivity(method=method, names=names, indices=indices, samples=X, outputs=outputs,
                             summary=result.summary)
