"""Whole-process cost of the pint registry: built from pint's disk cache vs from scratch.

Runs ``geardyn stiffness --config`` on the classic-19-48 preset with its units spelled
outside the fast table of geardyn.units (``"3.2 millimeter"`` for ``"3.2 mm"``, so that pint
converts them; the preset's own spellings never build the registry) ``--repeat`` times each
way in fresh processes and reports the median wall time, plus the registry construction
alone. The registry alone is timed with a cache folder of its own; the command uses
geardyn.units' ``cache_folder=":auto:"``, the user-wide cache, which pint cannot use when an
entry names the definition files of a removed environment (seen with several venvs on one
machine): the command then shows no saving, since geardyn builds the registry in memory.
The accuracy check: both registries convert the preset's quantities to the same SI floats;
the script exits non-zero otherwise.

    .venv/bin/python benchmarks/bench_units.py [--repeat 5] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time

_REGISTRY = """
import time, pint
t = time.perf_counter()
u = pint.UnitRegistry({arg})
print(time.perf_counter() - t)
print(repr(float(u.Quantity(4.3659e-4, u.parse_units("kg m^2")).to("kg*m**2").magnitude)),
      repr(float(u.Quantity(1500, u.parse_units("rpm")).to("rad/s").magnitude)))
"""

_NO_CACHE = "import functools, pint, geardyn.units as U; U._registry = functools.lru_cache(1)(lambda: pint.UnitRegistry())\n"
# the preset with spellings pint must convert (none of them in geardyn.units.FAST_UNITS)
_CLI = (
    "import sys, tempfile\n"
    "from importlib import resources\n"
    "from geardyn.cli.main import main\n"
    "text = resources.files('geardyn.presets').joinpath('classic-19-48.toml').read_text()\n"
    "for a, b in ((' mm\"', ' millimeter\"'), (' Pa\"', ' pascal\"'), (' deg\"', ' arcdeg\"')):\n"
    "    text = text.replace(a, b)\n"
    "f = tempfile.NamedTemporaryFile('w', suffix='.toml', delete=False); f.write(text); f.close()\n"
    "sys.exit(main(['stiffness', '--config', f.name, '--json']))"
)


def _run(code: str) -> tuple[float, str]:
    t = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    return time.perf_counter() - t, out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    # pint's cache in a folder of its own: the user-wide one (":auto:") can hold entries that
    # name the definition files of another, since removed, environment (pint then fails with
    # FileNotFoundError, and geardyn.units builds the registry in memory)
    import tempfile

    cache = f"cache_folder={tempfile.mkdtemp(prefix='geardyn-pint-cache-')!r}"
    _run(_REGISTRY.format(arg=cache))  # fill the disk cache
    reg = {}
    values = {}
    for label, arg in (("cached", cache), ("uncached", "")):
        runs = [_run(_REGISTRY.format(arg=arg))[1].splitlines() for _ in range(a.repeat)]
        reg[label] = statistics.median(float(r[0]) for r in runs)
        values[label] = runs[0][1]
    cli = {
        "cached": statistics.median(_run(_CLI)[0] for _ in range(a.repeat)),
        "uncached": statistics.median(_run(_NO_CACHE + _CLI)[0] for _ in range(a.repeat)),
    }
    same = values["cached"] == values["uncached"]
    out = {
        "registry_cached_s": reg["cached"],
        "registry_uncached_s": reg["uncached"],
        "registry_saving_s": reg["uncached"] - reg["cached"],
        "stiffness_cmd_cached_s": cli["cached"],
        "stiffness_cmd_uncached_s": cli["uncached"],
        "stiffness_cmd_saving_s": cli["uncached"] - cli["cached"],
        "same_conversions": same,
    }
    if a.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k:28s} {v:.3f}" if isinstance(v, float) else f"{k:28s} {v}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
