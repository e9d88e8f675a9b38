"""Atomic output: nothing half-written, links written through, special files refused."""

from __future__ import annotations

import os

import pytest

from geardyn.errors import ConfigError
from geardyn.io import atomic_path, check_writable


def test_success_and_failure(tmp_path):
    target = tmp_path / "a.txt"
    with atomic_path(target) as tmp:
        tmp.write_text("ok")
    assert target.read_text() == "ok"
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("writer failed")
    assert target.read_text() == "ok"  # untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]  # no temp file left
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask  # not mkstemp's 0600


def test_symlink_written_through(tmp_path):
    real = tmp_path / "real.csv"
    real.write_text("old")
    link = tmp_path / "link.csv"
    link.symlink_to(real)
    with atomic_path(link) as tmp:
        tmp.write_text("new")
    assert link.is_symlink() and real.read_text() == "new"


@pytest.mark.parametrize("bad, match", [("/dev/null", "not a regular file"), ("-", "give a file name")])
def test_special_targets_refused(bad, match):
    with pytest.raises(ConfigError, match=match):
        check_writable(bad)


def test_missing_or_unwritable_folder(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        check_writable(tmp_path / "nope" / "x.csv")
    with pytest.raises(ConfigError, match="it is a folder"):
        check_writable(tmp_path)
    # /proc accepts no new files, even for root (permission bits alone would not tell)
    if os.path.isdir("/proc"):
        with pytest.raises(ConfigError, match="cannot write"):
            check_writable("/proc/geardyn-test.csv")
