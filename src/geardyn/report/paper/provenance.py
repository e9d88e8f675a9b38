"""Where a report came from: geardyn version and commit, machine, library versions."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from pathlib import Path

__all__ = ["git_commit", "machine_summary", "provenance"]


def git_commit(*folders: Path) -> dict:
    """The commit (and whether the tree has local changes) of the first git checkout found.

    Parameters
    ----------
    folders
        Folders to try in order (the installed package's folder, then the working folder).
    """
    for folder in folders:
        try:
            top = subprocess.run(["git", "-C", str(folder), "rev-parse", "--show-toplevel"], capture_output=True,
                                 text=True, timeout=10)
            if top.returncode != 0:
                continue
            root = Path(top.stdout.strip())
            if not (root / "pyproject.toml").is_file() or "geardyn" not in (root / "pyproject.toml").read_text(
                    encoding="utf-8", errors="replace"):
                continue
            head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                                  timeout=10)
            dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                                   capture_output=True, text=True, timeout=10)
            if head.returncode == 0:
                return {"commit": head.stdout.strip(), "dirty": bool(dirty.stdout.strip()), "source": str(root)}
        except (OSError, subprocess.SubprocessError):
            continue
    return {"commit": "unknown (not run from a git checkout)", "dirty": False, "source": ""}


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8", errors="replace").splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine_summary() -> dict:
    """CPU, core count, memory, OS and the versions of the numerical libraries."""
    from importlib.metadata import PackageNotFoundError, version

    libs = {}
    for name in ("numpy", "scipy", "numba", "xarray", "h5netcdf", "matplotlib", "jinja2", "pint"):
        try:
            libs[name] = version(name)
        except PackageNotFoundError:
            libs[name] = "not installed"
    mem = ""
    try:
        pages = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        mem = f"{pages / 2**30:.1f} GiB"
    except (ValueError, OSError, AttributeError):
        pass
    return {"cpu": _cpu_model(), "cores": os.cpu_count(), "memory": mem, "os": platform.platform(),
            "python": sys.version.split()[0], "libraries": libs}


def provenance() -> dict:
    """Version, commit and machine of this run."""
    from geardyn import __version__
    import geardyn

    return {"geardyn_version": __version__,
            **git_commit(Path(geardyn.__file__).resolve().parent, Path.cwd()),
            "machine": machine_summary(),
            "command": " ".join([Path(sys.argv[0]).name, *sys.argv[1:]]) if sys.argv and sys.argv[0] else ""}
