"""Stable content fingerprints: a SHA-256 of the canonical JSON of an object's SI inputs.

A fingerprint identifies *what* was computed, not *when*: the same inputs give the same hex
string in every process, session and machine (no ``hash()`` salt, no ``id``, no wall time),
so it can key caches and de-duplicate sweep tasks.

Canonical form (:func:`canonical`):

* ``None``, ``bool``, ``int``, ``str`` as themselves; floats as their shortest round-trip
  ``repr`` (exact; ``-0.0`` and ``0.0`` differ, NaN and ±inf as the strings ``"nan"``,
  ``"inf"``, ``"-inf"``); numpy scalars as the matching Python value;
* arrays as ``{"array": dtype, "shape": [...], "sha256": ...}`` of their little-endian
  C-ordered bytes;
* mappings with their keys sorted, sequences as lists;
* objects with a ``fingerprint_data()`` method by what it returns, tagged with the class
  name; other dataclasses by their fields that take part in comparison (``compare=True``)
  and are not marked ``metadata={"fingerprint": False}``, tagged with the class name.

Changing the canonical form changes every fingerprint: :data:`FORMAT` is hashed with the
data, so a new format version never collides with an old one.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from typing import Any, Mapping

import numpy as np

__all__ = ["FORMAT", "canonical", "fingerprint"]

FORMAT = "geardyn-fingerprint/1"


def _float(x: float) -> Any:
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x


def canonical(obj: Any) -> Any:
    """The JSON-able canonical form of ``obj`` (see the module docstring).

    Parameters
    ----------
    obj
        A value made of numbers, strings, arrays, mappings, sequences and dataclasses.

    Returns
    -------
    object
        Plain JSON values (dict, list, str, int, float, bool, None).

    Raises
    ------
    TypeError
        For a value of a type the canonical form does not define (a set, a function, ...).
    """
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, (int, np.integer)) and not isinstance(obj, np.bool_):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, (float, np.floating)):
        return _float(float(obj))
    if isinstance(obj, np.ndarray):
        a = np.ascontiguousarray(obj)
        if a.dtype.byteorder == ">" or (a.dtype.byteorder == "=" and np.little_endian is False):
            a = a.astype(a.dtype.newbyteorder("<"))
        return {"array": a.dtype.str, "shape": list(a.shape), "sha256": hashlib.sha256(a.tobytes()).hexdigest()}
    hook = getattr(obj, "fingerprint_data", None)
    if callable(hook) and not isinstance(obj, type):
        return {"type": type(obj).__name__, "data": canonical(hook())}
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        data = {
            f.name: canonical(getattr(obj, f.name))
            for f in dataclasses.fields(obj)
            if f.compare and f.metadata.get("fingerprint", True)
        }
        return {"type": type(obj).__name__, "data": data}
    if isinstance(obj, Mapping):
        return {str(k): canonical(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, (list, tuple)):
        return [canonical(v) for v in obj]
    raise TypeError(f"no canonical form for {type(obj).__name__!r} values ({obj!r})")


def fingerprint(obj: Any) -> str:
    """SHA-256 hex digest of the canonical JSON of ``obj``.

    Parameters
    ----------
    obj
        Any value :func:`canonical` accepts.

    Returns
    -------
    str
        64 lowercase hex digits, the same for the same inputs in every process.

    Raises
    ------
    TypeError
        For a value without a canonical form.
    """
    text = json.dumps([FORMAT, canonical(obj)], sort_keys=True, separators=(",", ":"), ensure_ascii=True,
                      allow_nan=False)
    return hashlib.sha256(text.encode("ascii")).hexdigest()
