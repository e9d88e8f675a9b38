"""geardyn: spur-gear dynamics with tooth pitting.

The pipeline runs geometry → stiffness (healthy and faulted) → dynamics → signals →
sensitivity/sweeps → report. Import the pieces from their sub-packages, e.g.
``from geardyn.geometry import SpurGear, GearPair``. Two entry points for result files sit
here: :func:`open_run` and :func:`recompute`.
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__", "open_run", "recompute"]


def open_run(path):
    """Read a simulated record (``.nc``) with everything the signal analysis needs.

    See :func:`geardyn.dynamics.run.open_run` (imported on first use, so that ``import
    geardyn`` stays fast).

    Parameters
    ----------
    path
        The file written by ``geardyn simulate --out`` or ``SimulationResult.save``.

    Returns
    -------
    geardyn.dynamics.run.Run

    Raises
    ------
    ConfigError
        A missing file or one that is not a geardyn run.
    """
    from geardyn.dynamics.run import open_run as _open_run

    return _open_run(path)


def recompute(path):
    """Run again the computation stored in a result file, bit for bit, from the file alone.

    See :func:`geardyn.dynamics.recompute.recompute`.

    Parameters
    ----------
    path
        A run file (``.nc``) written by ``geardyn simulate --out`` or ``SimulationResult.save``
        (every solver: linear, backlash, run-up), or a frequency response's folder (``geardyn
        frequency-response --out DIR``) or its ``summary.json``.

    Returns
    -------
    geardyn.dynamics.SimulationResult or geardyn.dynamics.nonlinear.frequency_response.FrequencyResponse

    Raises
    ------
    ConfigError
        A missing file or one that is not a geardyn run.
    """
    from geardyn.dynamics.recompute import recompute as _recompute

    return _recompute(path)
