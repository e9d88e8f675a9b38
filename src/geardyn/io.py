"""File output that never leaves a half-written file behind."""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

from geardyn.errors import ConfigError

__all__ = ["atomic_path", "check_writable"]


def check_writable(path: str | Path) -> Path:
    """Fail early (before any computation) when ``path``'s folder does not exist."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise ConfigError(f"cannot write {str(p)!r}: folder {str(parent)!r} does not exist")
    if p.is_dir():
        raise ConfigError(f"cannot write {str(p)!r}: it is a folder")
    return p


@contextmanager
def atomic_path(path: str | Path):
    """Yield a temporary path beside ``path``; move it into place only on success.

    Writers (matplotlib ``savefig``, xarray ``to_netcdf``, ``numpy.savetxt``) write to the
    yielded path; if they raise, the temporary file is removed and ``path`` is untouched.
    """
    target = check_writable(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix, dir=target.parent or ".")
    os.close(fd)
    # mkstemp creates the file 0600; give the result the mode a plain open() would have
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        yield Path(tmp)
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
