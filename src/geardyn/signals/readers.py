"""Signals from geardyn runs and from measured files (CSV, WAV, NetCDF, HDF5).

* :func:`signal_from_run`: any channel of a geardyn run, from a result file (NetCDF, read by
  :func:`geardyn.open_run`), an ``xarray.Dataset`` or a
  :class:`~geardyn.dynamics.SimulationResult` in memory (so studies need no file). fs,
  speed and both gears' teeth come from the run; a ``steady`` run is marked periodic with
  its period (one revolution of the damaged gear).
* :func:`read_signal`: a file by its extension — ``.csv``/``.txt`` (a column by name or
  index; fs from ``fs`` or from a ``time`` column), ``.wav`` (``scipy.io.wavfile``; integer
  PCM scaled to ±1 full scale), ``.nc`` (a geardyn run, or any NetCDF variable with fs from
  its attributes ``fs_Hz``/``fs`` or its time coordinate), ``.h5``/``.hdf5`` (a dataset by
  path, fs from its attributes or ``fs``). ``rpm`` (of ``shaft``), ``teeth`` and ``fs``
  supply or override what the file says; ``tach`` names a once-per-revolution tachometer
  channel of the same file (variable speed).
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from geardyn.errors import ConfigError, SignalError
from geardyn.signals.orders import tach_pulses
from geardyn.signals.signal import Signal, _check_shaft

__all__ = ["HOUSING_CHANNEL", "list_run_channels", "read_signal", "run_bearings", "run_sensor", "signal_from_run"]

# a derived channel of every run: the housing accelerometer of geardyn.signals.transfer
HOUSING_CHANNEL = "housing_acc"

_RUN_FORMAT = "geardyn.dynamics/1"


def _gear_teeth_from_toml(text: str, z1: int, rb1: float | None, rb2: float | None) -> int:
    """z2 from the run's configuration; from the base-radius ratio when it has none."""
    if text:
        import tomllib

        try:
            z2 = tomllib.loads(text).get("gear", {}).get("n_teeth")
        except tomllib.TOMLDecodeError:
            z2 = None
        if isinstance(z2, int) and z2 >= 1:
            return z2
    if rb1 and rb2:  # equal module and pressure angle: base radii are in the ratio of the teeth
        return int(round(z1 * rb2 / rb1))
    raise SignalError("the run does not say the gear's teeth; give teeth=(z1, z2)")


def _dataset_channels(ds) -> list[str]:
    return [str(name) for name, v in ds.data_vars.items() if v.dims == ("time",)]


def list_run_channels(source) -> list[str]:
    """Channel names of a geardyn run (``dte``, ``mesh_force``, ``y1_ddot``, ...).

    Parameters
    ----------
    source
        A result file path, an ``xarray.Dataset`` or a ``SimulationResult``.
    """
    return _dataset_channels(_as_dataset(source))


def _as_dataset(source):
    from geardyn.dynamics.results import SimulationResult, load_dataset

    if isinstance(source, SimulationResult):
        return source.to_dataset()
    if isinstance(source, (str, Path)):
        return load_dataset(source)
    return source


def run_bearings(source) -> tuple[tuple[float, float], tuple[float, float]]:
    """((k1, c1), (k2, c2)): stiffness (N/m) and damping (N s/m) of the pinion and gear bearings.

    Parameters
    ----------
    source
        A ``SimulationResult``, a run file or its Dataset.
    """
    from geardyn.dynamics.results import SimulationResult

    if isinstance(source, SimulationResult):
        p = source.model.params
        d = {k: getattr(p, k) for k in ("pinion_bearing_stiffness", "pinion_bearing_damping",
                                         "gear_bearing_stiffness", "gear_bearing_damping")}
    else:
        import json

        d = json.loads(_as_dataset(source).attrs["dynamics_parameters_json"])
    return ((float(d["pinion_bearing_stiffness"]), float(d["pinion_bearing_damping"])),
            (float(d["gear_bearing_stiffness"]), float(d["gear_bearing_damping"])))


def run_sensor(source):
    """The :class:`~geardyn.signals.transfer.SensorModel` of a run: its configuration's
    ``[sensor]`` table, else the default model.

    Parameters
    ----------
    source
        A ``SimulationResult``, a run file or its Dataset.

    Raises
    ------
    ConfigError
        A bad ``[sensor]`` table.
    """
    import tomllib

    from geardyn.dynamics.results import SimulationResult
    from geardyn.signals.transfer import SensorModel

    text = source.model.config_toml if isinstance(source, SimulationResult) else _as_dataset(source).attrs.get("config_toml")
    table = {}
    if text:
        try:
            table = tomllib.loads(str(text)).get("sensor", {})
        except tomllib.TOMLDecodeError:
            table = {}
    return SensorModel.from_mapping(table)


def signal_from_run(source, channel: str = "dte", *, period: bool = False) -> Signal:
    """One channel of a geardyn run as a :class:`Signal`.

    Parameters
    ----------
    source
        A result file (NetCDF, :meth:`SimulationResult.save`), an ``xarray.Dataset`` of one,
        or a :class:`~geardyn.dynamics.SimulationResult`.
    channel
        A variable along ``time``: ``dte`` (m), ``mesh_force`` (N), ``mesh_stiffness``,
        ``y1``/``y1_dot``/``y1_ddot``, ``y2...``, ``theta1...`` (deviations from the nominal
        rotation); or ``housing_acc`` (m/s²), the housing accelerometer of
        :func:`geardyn.signals.transfer.housing_signal` with the run's ``[sensor]`` table.
    period
        Return only the first period of a periodic (``steady``) run: one revolution of the
        damaged gear, which the whole record repeats (see :meth:`Signal.one_period`).

    Raises
    ------
    ConfigError
        A file that is not a geardyn run.
    SignalError
        An unknown channel, ``period`` for a run that is not periodic.
    """
    if isinstance(source, (str, Path)) and channel != HOUSING_CHANNEL and _describes_itself(source):
        sig = _signal_from_file(source, channel)  # a self-describing run: no geardyn.dynamics, no xarray
        return sig.one_period() if period else sig
    from geardyn.dynamics.results import SimulationResult, load_dataset

    if channel == HOUSING_CHANNEL:
        from geardyn.signals.transfer import housing_signal

        data = _as_dataset(source) if isinstance(source, (str, Path)) else source
        sig = housing_signal(data, run_sensor(data))
        if isinstance(source, (str, Path)):
            sig = sig.with_samples(sig.samples, source=str(source))
        return sig.one_period() if period else sig
    if isinstance(source, SimulationResult):
        return _signal_from_result(source, channel, period=period)
    if isinstance(source, (str, Path)):
        # a run written before runs described themselves: its attributes and stored config
        ds = load_dataset(source)  # a missing file or not a run: ConfigError
        src = str(source)
    else:
        ds = _as_dataset(source)
        src = "geardyn run"
    if ds.attrs.get("format") != _RUN_FORMAT:
        raise ConfigError(f"{source!r} is not a geardyn dynamics result (format {ds.attrs.get('format')!r})")
    names = _dataset_channels(ds)
    if channel not in names:
        raise SignalError(f"channel {channel!r} does not exist; the run has {', '.join(names)}")
    a = ds.attrs
    import json

    z1 = int(a["n_teeth_pinion"])
    z2 = _gear_teeth_from_toml(str(a.get("config_toml", "")), z1, a.get("pinion_base_radius_m"), a.get("gear_base_radius_m"))
    sampling = json.loads(a["sampling_json"])
    per = int(sampling["samples_per_mesh"]) * int(sampling["n_mesh_cycles"])
    periodic = str(a.get("solver")) == "steady"
    sig = Signal(samples=np.asarray(ds[channel].values, dtype=float), fs=float(a["fs_Hz"]),
                 unit=str(ds[channel].attrs.get("units", "")), channel=channel, speed=float(a["speed_rad_per_s"]),
                 n_teeth=(z1, z2), periodic=periodic, period_samples=per if periodic and per <= ds.sizes["time"] else None,
                 source=src)
    return sig.one_period() if period else sig


def _describes_itself(path) -> bool:
    """Whether a file is a run that records both gears' teeth (attributes only, no data read)."""
    return _run_attributes(path) is not None


def _run_attributes(path) -> dict | None:
    """The attributes of a self-describing run file (h5netcdf, no data read); None for any
    other file (whose reader words the error)."""
    p = Path(path)
    if not p.is_file():
        return None
    st = p.stat()
    return _cached_run_attributes(str(p.resolve()), st.st_mtime_ns, st.st_size)


@lru_cache(maxsize=16)
def _cached_run_attributes(path: str, mtime_ns: int, size: int) -> dict | None:
    # keyed by the file's state: read_signal and signal_from_run both ask, the file is opened once
    from geardyn.io import read_netcdf

    try:
        attrs, _ = read_netcdf(path)
    except ConfigError:
        return None
    return attrs if attrs.get("format") == _RUN_FORMAT and "n_teeth_gear" in attrs else None


def _signal_from_file(path, channel: str) -> Signal:
    """A channel of a run file: its attributes and that one variable (h5netcdf), the values
    :func:`geardyn.open_run` gives (tests/test_signals_readers.py compares the two); through
    ``open_run`` when the variable is missing or CF-encoded (its errors and decoding)."""
    from geardyn.io import read_netcdf

    a, found = read_netcdf(path, [channel])
    if channel in found:
        values, attrs = found[channel]
        fill = attrs.get("_FillValue", np.nan)
        if values.ndim == 1 and not {"scale_factor", "add_offset"} & set(attrs) and np.isnan(fill):
            return _run_signal(np.array(values, dtype=float), str(attrs.get("units", "")), channel, path,
                               fs=float(a["fs_Hz"]), speed=float(a["speed_rad_per_s"]), solver=str(a["solver"]),
                               samples_per_mesh=int(a["samples_per_mesh"]),
                               teeth=(int(a["n_teeth_pinion"]), int(a["n_teeth_gear"])))
    from geardyn import open_run

    run = open_run(path)
    if channel not in run.channels:
        raise SignalError(f"channel {channel!r} does not exist; the run has {', '.join(run.channels)}")
    ch = run.channels[channel]
    return _run_signal(np.array(ch.values, dtype=float), ch.units, channel, path, fs=run.fs, speed=run.pinion_speed,
                       solver=run.solver, samples_per_mesh=run.samples_per_mesh,
                       teeth=(run.n_teeth_pinion, run.n_teeth_gear))


def _run_signal(x, unit: str, channel: str, path, *, fs, speed, solver, samples_per_mesh, teeth) -> Signal:
    per = _steady_period(x, samples_per_mesh, teeth) if solver == "steady" else None
    return Signal(samples=x, fs=fs, unit=unit, channel=channel, speed=speed, n_teeth=teeth, periodic=per is not None,
                  period_samples=per, source=str(path))


def _steady_period(x: np.ndarray, samples_per_mesh: int, teeth: tuple[int, int]) -> int | None:
    """The period of a ``steady`` record, found on the data: the shortest of one mesh cycle,
    one revolution of either gear or the hunting period after which the record repeats
    itself exactly (a steady record is its period tiled, bit for bit)."""
    z1, z2 = teeth
    for cycles in sorted({1, z1, z2, math.lcm(z1, z2)}):
        p = samples_per_mesh * cycles
        if p < x.size and np.array_equal(x[p:], x[:-p]):
            return p
    return None


def _signal_from_result(result, channel: str, *, period: bool) -> Signal:
    from geardyn.dynamics.model import DOF_NAMES, DOF_UNITS

    channels: dict[str, tuple[Any, str]] = {"dte": (lambda: result.dte, "m"),
                                            "mesh_force": (lambda: result.mesh_force, "N"),
                                            "mesh_stiffness": (lambda: result.mesh_stiffness, "N/m")}
    for i, (name, unit) in enumerate(zip(DOF_NAMES, DOF_UNITS)):
        channels[name] = (lambda i=i: result.displacement[:, i], unit)
        channels[f"{name}_dot"] = (lambda i=i: result.velocity[:, i], f"{unit}/s")
        channels[f"{name}_ddot"] = (lambda i=i: result.acceleration[:, i], f"{unit}/s^2")
    if channel not in channels:
        raise SignalError(f"channel {channel!r} does not exist; the run has {', '.join(channels)}")
    get, unit = channels[channel]
    m = result.model
    z1 = int(m.n_teeth_pinion)
    z2 = _gear_teeth_from_toml(m.config_toml or "", z1, m.pinion_base_radius, m.gear_base_radius)
    periodic = result.solver == "steady"
    per = result.sampling.samples_per_period
    sig = Signal(samples=np.asarray(get(), dtype=float), fs=result.fs, unit=unit, channel=channel, speed=result.speed,
                 n_teeth=(z1, z2), periodic=periodic, period_samples=per if periodic and per <= result.time.size else None,
                 source="SimulationResult")
    return sig.one_period() if period else sig


# ---------------------------------------------------------------------------------------------
def _speed_of(rpm: float | None, shaft: str, teeth) -> float | None:
    if rpm is None:
        return None
    if not (math.isfinite(rpm) and rpm > 0):
        raise SignalError(f"rpm={rpm!r} must be finite and > 0")
    f = rpm / 60.0
    if shaft == "gear":
        if teeth is None:
            raise SignalError("rpm of the gear shaft needs the teeth (--teeth Z1,Z2) to give the pinion speed")
        f = f * teeth[1] / teeth[0]
    return 2 * math.pi * f


def read_signal(path: str | Path, *, channel: str | int | None = None, fs: float | None = None,
                rpm: float | None = None, shaft: str = "pinion", teeth: tuple[int, int] | None = None,
                tach: str | int | None = None) -> Signal:
    """A :class:`Signal` from a file, chosen by its extension (see the module docstring).

    Parameters
    ----------
    path
        ``.nc`` (geardyn run or NetCDF variable), ``.csv``/``.txt``, ``.wav``, ``.h5``/``.hdf5``.
    channel
        Variable, column (name or 0-based index) or dataset path; default ``dte`` for a run,
        else the first data column / variable / WAV channel 0.
    fs
        Sampling frequency, Hz, when the file does not say it (it overrides the file).
    rpm
        Speed of ``shaft``, rev/min (it overrides a run's).
    shaft
        The shaft ``rpm`` refers to.
    teeth
        (z1, z2) when the file does not say them.
    tach
        A once-per-revolution tachometer channel of the same file, on ``shaft``.

    Raises
    ------
    SignalError
        No fs, rpm <= 0, NaN samples, a channel that does not exist, an unknown extension.
    ConfigError
        A file that does not exist or cannot be read.
    """
    p = Path(path)
    _check_shaft(shaft)
    if not p.is_file():
        raise ConfigError(f"signal file {str(p)!r} does not exist")
    if fs is not None and not (math.isfinite(fs) and fs > 0):
        raise SignalError(f"fs={fs!r} Hz must be finite and > 0")
    ext = p.suffix.lower()
    readers = {".csv": _read_csv, ".txt": _read_csv, ".wav": _read_wav, ".nc": _read_netcdf,
               ".h5": _read_hdf5, ".hdf5": _read_hdf5}
    if ext not in readers:
        raise SignalError(f"{str(p)!r}: unknown signal file type {ext!r}; use .nc, .csv, .txt, .wav, .h5 or .hdf5")
    samples, file_fs, unit, name, meta, tach_samples = readers[ext](p, channel, tach)
    fs_ = fs if fs is not None else file_fs
    if fs_ is None:
        raise SignalError(f"{str(p)!r}: the file does not give the sampling frequency; give --fs HZ")
    teeth_ = tuple(teeth) if teeth is not None else meta.get("n_teeth")
    speed = _speed_of(rpm, shaft, teeth_) if rpm is not None else meta.get("speed")
    pulses = None
    if tach_samples is not None:
        pulses = tach_pulses(tach_samples, fs_)
        if speed is None:  # mean speed from the pulses
            f_shaft = (pulses.size - 1) / (pulses[-1] - pulses[0])
            speed = _speed_of(60 * f_shaft, shaft, teeth_)
    periodic = bool(meta.get("periodic", False)) and fs is None and rpm is None
    return Signal(samples=samples, fs=fs_, unit=unit, channel=name, speed=speed, n_teeth=teeth_, tach=pulses,
                  tach_shaft=shaft, periodic=periodic, period_samples=meta.get("period_samples") if periodic else None,
                  source=str(p))


def _read_csv(p: Path, channel, tach):
    import csv

    try:
        with open(p, newline="", encoding="utf-8") as fh:
            first = fh.readline()
    except UnicodeDecodeError as exc:  # e.g. a NetCDF file named .csv (found by the fuzz campaign)
        raise SignalError(f"{str(p)!r}: not a UTF-8 text table ({exc.reason} at byte {exc.start})") from None
    try:
        dialect = csv.Sniffer().sniff(first, delimiters=",;\t ")
        delim = dialect.delimiter
    except csv.Error:
        delim = ","
    cells = [c.strip() for c in first.strip().split(delim) if c.strip() != "" or delim != " "]
    header = not all(_is_number(c) for c in cells)
    try:
        data = np.loadtxt(p, delimiter=None if delim == " " else delim, skiprows=1 if header else 0, ndmin=2)
    except ValueError as exc:
        raise SignalError(f"{str(p)!r}: not a numeric table ({exc})") from None
    names = cells if header else [str(i) for i in range(data.shape[1])]
    time_col = next((i for i, n in enumerate(names) if n.lower() in ("time", "time_s", "t", "t_s")), None)
    fs = None
    if time_col is not None and data.shape[0] > 1:
        dt = np.diff(data[:, time_col])
        if np.all(dt > 0) and np.ptp(dt) <= 1e-6 * dt.mean():
            fs = 1.0 / dt.mean()

    def column(key, what):
        if key is None:
            choices = [i for i in range(data.shape[1]) if i != time_col]
            if not choices:
                raise SignalError(f"{str(p)!r}: no data column")
            return choices[0]
        if isinstance(key, int) or (isinstance(key, str) and key.isdigit() and key not in names):
            i = int(key)
            if not (0 <= i < data.shape[1]):
                raise SignalError(f"{str(p)!r}: {what} column {i} does not exist (0..{data.shape[1] - 1})")
            return i
        if key not in names:
            raise SignalError(f"{str(p)!r}: {what} {key!r} does not exist; the columns are {', '.join(names)}")
        return names.index(key)

    i = column(channel, "channel")
    tach_samples = data[:, column(tach, "tach")] if tach is not None else None
    return data[:, i], fs, "", names[i], {}, tach_samples


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _read_wav(p: Path, channel, tach):
    from scipy.io import wavfile

    try:
        rate, data = wavfile.read(p)
    except ValueError as exc:
        raise SignalError(f"{str(p)!r}: not a WAV file scipy can read ({exc})") from None
    data = np.atleast_2d(data.T).T if data.ndim == 1 else data
    unit = ""
    if np.issubdtype(data.dtype, np.integer):
        info = np.iinfo(data.dtype)
        scale = max(abs(info.min), info.max)
        data = data.astype(float) / scale
        unit = "full scale"
    data = np.asarray(data, dtype=float)

    def col(key, what):
        i = 0 if key is None else key
        try:
            i = int(i)
        except (TypeError, ValueError):
            raise SignalError(f"{str(p)!r}: a WAV {what} is a channel index 0..{data.shape[1] - 1}, got {key!r}") from None
        if not (0 <= i < data.shape[1]):
            raise SignalError(f"{str(p)!r}: {what} channel {i} does not exist (0..{data.shape[1] - 1})")
        return i

    i = col(channel, "channel")
    tach_samples = data[:, col(tach, "tach")] if tach is not None else None
    return data[:, i], float(rate), unit, f"channel {i}", {}, tach_samples


def _fs_from_attrs(attrs) -> float | None:
    for key in ("fs_Hz", "fs", "sampling_frequency", "sample_rate"):
        if key in attrs:
            try:
                return float(np.asarray(attrs[key]).ravel()[0])
            except (TypeError, ValueError):
                pass
    return None


def _read_netcdf(p: Path, channel, tach):
    if tach is None and _describes_itself(p):  # a run: its attributes and the one channel, not the whole file
        sig = signal_from_run(p, "dte" if channel is None else str(channel))
        meta = {"n_teeth": sig.n_teeth, "speed": sig.speed, "periodic": sig.periodic,
                "period_samples": sig.period_samples}
        return sig.samples, sig.fs, sig.unit, sig.channel, meta, None
    import xarray as xr

    try:
        with xr.open_dataset(p, engine="h5netcdf") as ds:
            ds.load()
    except Exception as exc:  # h5netcdf/h5py raise several types on foreign files
        raise ConfigError(f"{str(p)!r}: not a NetCDF file xarray can read ({exc})") from None
    if ds.attrs.get("format") == _RUN_FORMAT:
        sig = signal_from_run(p, "dte" if channel is None else str(channel))
        meta = {"n_teeth": sig.n_teeth, "speed": sig.speed, "periodic": sig.periodic,
                "period_samples": sig.period_samples}
        tach_samples = _variable(ds, tach, p)[0] if tach is not None else None
        return sig.samples, sig.fs, sig.unit, sig.channel, meta, tach_samples
    samples, var = _variable(ds, channel, p)
    fs = _fs_from_attrs(var.attrs) or _fs_from_attrs(ds.attrs)
    if fs is None and var.dims:
        coord = ds.coords.get(var.dims[0])
        if coord is not None and coord.size > 1:
            dt = np.diff(np.asarray(coord.values, dtype=float))
            if np.all(dt > 0) and np.ptp(dt) <= 1e-6 * dt.mean():
                fs = 1.0 / dt.mean()
    tach_samples = _variable(ds, tach, p)[0] if tach is not None else None
    return samples, fs, str(var.attrs.get("units", "")), str(var.name), {}, tach_samples


def _variable(ds, name, p: Path):
    names = [str(n) for n, v in ds.data_vars.items() if v.ndim == 1]
    if name is None:
        if not names:
            raise SignalError(f"{str(p)!r}: no 1-D variable")
        name = names[0]
    if str(name) not in names:
        raise SignalError(f"{str(p)!r}: variable {name!r} does not exist; the 1-D variables are {', '.join(names)}")
    var = ds[str(name)]
    return np.asarray(var.values, dtype=float), var


def _read_hdf5(p: Path, channel, tach):
    import h5py

    try:
        fh = h5py.File(p, "r")
    except OSError as exc:
        raise ConfigError(f"{str(p)!r}: not an HDF5 file ({exc})") from None
    with fh:
        found: list[str] = []
        fh.visititems(lambda n, obj: found.append(n) if isinstance(obj, h5py.Dataset) and obj.ndim == 1 else None)

        def get(key, what):
            k = found[0] if key is None and found else key
            if k is None or str(k) not in found:
                raise SignalError(f"{str(p)!r}: {what} dataset {key!r} does not exist; the 1-D datasets are "
                                  f"{', '.join(found) or 'none'}")
            return fh[str(k)]

        ds = get(channel, "channel")
        samples = np.asarray(ds[...], dtype=float)
        fs = _fs_from_attrs(ds.attrs) or _fs_from_attrs(fh.attrs)
        unit = ds.attrs.get("units", "")
        unit = unit.decode() if isinstance(unit, bytes) else str(unit)
        tach_samples = np.asarray(get(tach, "tach")[...], dtype=float) if tach is not None else None
        return samples, fs, unit, str(ds.name).lstrip("/"), {}, tach_samples
