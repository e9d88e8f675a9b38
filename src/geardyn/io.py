"""File output that never leaves a half-written file behind."""

from __future__ import annotations

import os
import stat
import tempfile
from contextlib import contextmanager
from pathlib import Path

from geardyn.errors import ConfigError

__all__ = ["atomic_path", "check_writable"]


def _target(path: str | Path) -> Path:
    """The file a write to ``path`` lands in: symlinks followed, so a link stays a link."""
    p = Path(path)
    if str(path) in ("", "-"):
        raise ConfigError(f"cannot write {str(path)!r}: give a file name (standard output is not supported)")
    return p.resolve() if p.is_symlink() else p


def _temp_file(target: Path) -> str:
    parent = target.parent if str(target.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix, dir=parent)
    except OSError as exc:
        raise ConfigError(f"cannot write {str(target)!r}: {exc.strerror or exc}") from None
    os.close(fd)
    return tmp


def check_writable(path: str | Path) -> Path:
    """Fail early (before any computation) unless a regular file can be written at ``path``.

    Checks that the folder exists and accepts a new file (by creating and removing a trial
    file), and that ``path`` is not a folder, a device or another special file.
    """
    target = _target(path)
    parent = target.parent if str(target.parent) else Path(".")
    if not parent.is_dir():
        raise ConfigError(f"cannot write {str(path)!r}: folder {str(parent)!r} does not exist")
    if target.is_dir():
        raise ConfigError(f"cannot write {str(path)!r}: it is a folder")
    if target.exists() and not stat.S_ISREG(target.stat().st_mode):
        raise ConfigError(f"cannot write {str(path)!r}: it exists and is not a regular file")
    os.unlink(_temp_file(target))
    return target


@contextmanager
def atomic_path(path: str | Path):
    """Yield a temporary path beside ``path``; move it into place only on success.

    Writers (matplotlib ``savefig``, xarray ``to_netcdf``, ``numpy.savetxt``) write to the
    yielded path; if they raise, the temporary file is removed and ``path`` is untouched.
    A symlink is written through (its target is replaced, the link kept); an existing file
    is replaced.
    """
    target = check_writable(path)
    tmp = _temp_file(target)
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
