"""Run again the computation a result file records, from the file alone.

The top of :mod:`geardyn.dynamics`: it reads results (:mod:`geardyn.dynamics.results`) and
runs the solvers (:func:`geardyn.dynamics.simulate.simulate`) and the frequency responses
(:mod:`geardyn.dynamics.nonlinear.frequency_response`), none of which import it.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from geardyn.dynamics.results import load_dataset, model_from_dataset
from geardyn.errors import ConfigError, GeardynError

__all__ = ["recompute"]


def recompute(source):
    """Run again the computation stored in a result file (path) or Dataset, from it alone.

    A run file (``geardyn simulate --out run.nc``, :meth:`SimulationResult.save`): the model
    comes from :func:`model_from_dataset` and the options of the stored run (its
    ``options_json`` attribute) are passed to :func:`~geardyn.dynamics.simulate.simulate`,
    for every solver (linear, backlash, run-up). A frequency response (``geardyn
    frequency-response --out DIR``: the folder or its ``summary.json``): the sweeps again
    from the ``inputs`` it records
    (:func:`~geardyn.dynamics.nonlinear.frequency_response.recompute_frequency_response`).

    Parameters
    ----------
    source
        A result file or folder (str or path) or an open Dataset of a run.

    Returns
    -------
    SimulationResult or FrequencyResponse

    Raises
    ------
    ConfigError
        A file that cannot be opened or is not a geardyn result, or a damaged or incomplete
        result (missing or unreadable attributes).
    ParameterError
        Stored model parameters or options that are rejected.
    SolverError
        A run that the solver cannot complete (see :func:`~geardyn.dynamics.simulate.simulate`).
    """
    from geardyn.dynamics.simulate import simulate

    if isinstance(source, (str, Path)) and (Path(source).is_dir() or Path(source).suffix.lower() == ".json"):
        return _recompute_frequency_response(Path(source))
    ds = load_dataset(source) if isinstance(source, (str, Path)) else source
    try:
        options = json.loads(ds.attrs["options_json"])
        model = model_from_dataset(ds)
    except (KeyError, TypeError, ValueError) as exc:  # a damaged or hand-edited file
        if isinstance(exc, GeardynError):
            raise
        raise ConfigError(f"{source if isinstance(source, (str, Path)) else 'dataset'}: "
                          f"not a complete geardyn result ({type(exc).__name__}: {exc})") from None
    if "profile" in options:  # a run-up: its speed profile as stored
        from geardyn.dynamics.nonlinear.speed_profile import SpeedProfile

        prof = options["profile"]
        options = {**options, "profile": SpeedProfile(np.asarray(prof["times_s"]), np.asarray(prof["speeds_rad_per_s"]),
                                                      description=prof.get("description", ""))}
    return simulate(model, **options)


def _recompute_frequency_response(path: Path):
    """The sweeps of a frequency response's folder or ``summary.json``, run again."""
    from geardyn.dynamics.nonlinear.frequency_response import recompute_frequency_response
    from geardyn.io import read_text

    file = path / "summary.json" if path.is_dir() else path
    try:
        inputs = json.loads(read_text(file, what="frequency-response summary"))["inputs"]
    except (KeyError, TypeError, ValueError) as exc:
        if isinstance(exc, GeardynError):
            raise
        raise ConfigError(f"{str(file)!r} is not a geardyn frequency-response summary with its inputs "
                          f"({type(exc).__name__}: {exc})") from None
    return recompute_frequency_response(inputs)
