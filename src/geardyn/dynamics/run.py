"""A simulated record read back from its NetCDF file: everything the signal analysis needs.

:func:`open_run` returns a frozen :class:`Run` with the sampling rate, both shaft speeds,
the mesh frequency, the teeth of both gears, every channel as a read-only array with its
unit, the configuration text and the faults, from the file alone. The file is written by
:meth:`SimulationResult.save <geardyn.dynamics.SimulationResult.save>` (``geardyn simulate
--out``); :func:`geardyn.dynamics.recompute` runs it again bit for bit.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from geardyn.dynamics.model import DOF_NAMES

__all__ = ["Channel", "Run", "open_run"]


@dataclass(frozen=True, eq=False)
class Channel:
    """One recorded signal.

    Parameters
    ----------
    name
        Its variable name in the file (``dte``, ``mesh_force``, ``y1``, ``theta1_dot``, ...).
    values
        (n,) samples at the run's ``time``, read-only.
    units
        Its unit (``"m"``, ``"N"``, ``"rad/s^2"``).
    long_name
        A description (may be empty).
    """

    name: str
    values: np.ndarray = field(repr=False)
    units: str
    long_name: str = ""


@dataclass(frozen=True, eq=False)
class Run:
    """A simulated record and what the signal analysis needs to read it.

    Parameters
    ----------
    path
        The file it came from.
    fs
        Sampling frequency, Hz.
    time
        (n,) sample times from 0, s (read-only).
    pinion_speed, gear_speed
        Shaft speeds, rad/s.
    pinion_shaft_frequency, gear_shaft_frequency
        Shaft rotation frequencies, Hz.
    mesh_frequency
        Tooth-mesh frequency, Hz.
    n_teeth_pinion, n_teeth_gear
        z1, z2.
    samples_per_mesh
        Samples per mesh period (an integer: the record is synchronous with the mesh).
    channels
        Name -> :class:`Channel`: ``dte`` (m), ``mesh_force`` (N), ``mesh_stiffness`` (N/m),
        and for each DOF of ``DOF_NAMES`` its displacement, ``_dot`` and ``_ddot``.
    solver, options
        The solver that ran and every option of the run.
    faults
        The faults (:class:`~geardyn.stiffness.faults.pits.Pit`, ...), and ``fault_sources``
        how they were made (JSON records).
    fault_sources
        See ``faults``.
    config_toml
        The configuration's text.
    pair
        Both gears' parameters (SI, units in the keys).
    conventions
        DOF, sign and offset conventions (DTE = pᵀq, force = k·δ + c·δ̇, ...).
    software
        ``geardyn_version`` and, when written from a git checkout, ``git_commit``.
    fingerprint
        The run's content fingerprint.
    """

    path: Path
    fs: float
    time: np.ndarray = field(repr=False)
    pinion_speed: float
    gear_speed: float
    pinion_shaft_frequency: float
    gear_shaft_frequency: float
    mesh_frequency: float
    n_teeth_pinion: int
    n_teeth_gear: int
    samples_per_mesh: int
    channels: Mapping[str, Channel] = field(repr=False)
    solver: str
    options: Mapping[str, Any] = field(repr=False)
    faults: tuple = field(repr=False)
    fault_sources: tuple = field(repr=False)
    config_toml: str = field(repr=False)
    pair: Mapping[str, Any] = field(repr=False)
    conventions: Mapping[str, str] = field(repr=False)
    software: Mapping[str, str] = field(repr=False)
    fingerprint: str = field(repr=False)

    def __getitem__(self, name: str) -> np.ndarray:
        """The values of channel ``name`` (see :attr:`channels`)."""
        return self.channels[name].values

    @property
    def pinion_rpm(self) -> float:
        """Pinion speed, rpm."""
        return self.pinion_speed * 60 / (2 * math.pi)


def open_run(path: str | Path) -> Run:
    """Read a simulated record written by ``geardyn simulate --out`` or ``SimulationResult.save``.

    Parameters
    ----------
    path
        The ``.nc`` file.

    Returns
    -------
    Run

    Raises
    ------
    ConfigError
        A missing file, one that is not a geardyn run, or one written before runs described
        themselves (no gear-tooth count).
    """
    from geardyn.dynamics.results import load_dataset
    from geardyn.errors import ConfigError
    from geardyn.stiffness.faults.registry import fault_from_dict

    ds = load_dataset(path)
    a = ds.attrs
    if "n_teeth_gear" not in a:
        raise ConfigError(f"{str(path)!r} does not record the gear's teeth (written by an older geardyn)")
    channels: dict[str, Channel] = {}
    names = ["dte", "mesh_force", "mesh_stiffness"]
    for dof in DOF_NAMES:
        names += [dof, f"{dof}_dot", f"{dof}_ddot"]
    for name in names:
        var = ds[name]
        values = np.asarray(var.values, dtype=float)
        values.setflags(write=False)
        channels[name] = Channel(name, values, str(var.attrs.get("units", "")), str(var.attrs.get("long_name", "")))
    time = np.asarray(ds["time"].values, dtype=float)
    time.setflags(write=False)
    faults_rec = json.loads(a["faults_json"])
    z1, z2 = int(a["n_teeth_pinion"]), int(a["n_teeth_gear"])
    speed = float(a["speed_rad_per_s"])
    return Run(
        path=Path(path),
        fs=float(a["fs_Hz"]),
        time=time,
        pinion_speed=speed,
        gear_speed=speed * z1 / z2,
        pinion_shaft_frequency=float(a["pinion_shaft_Hz"]),
        gear_shaft_frequency=float(a["gear_shaft_Hz"]),
        mesh_frequency=float(a["mesh_frequency_Hz"]),
        n_teeth_pinion=z1,
        n_teeth_gear=z2,
        samples_per_mesh=int(a["samples_per_mesh"]),
        channels=channels,
        solver=str(a["solver"]),
        options=json.loads(a["options_json"]),
        faults=tuple(fault_from_dict(f) for f in faults_rec["faults"]),
        fault_sources=tuple(faults_rec["sources"]),
        config_toml=str(a.get("config_toml", "")),
        pair=json.loads(a["pair_json"]),
        conventions=json.loads(a["conventions_json"]),
        software={k: str(a[k]) for k in ("geardyn_version", "git_commit") if k in a},
        fingerprint=str(a["fingerprint"]),
    )
