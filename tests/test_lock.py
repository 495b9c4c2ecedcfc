"""The lock of exact versions (issue #25): ``make setup`` installs the versions the output hashes were recorded with."""

from __future__ import annotations

import re
import sys
from importlib import metadata

import pytest
from tooling import load_tool

lock = load_tool("lock")


def test_the_lock_pins_every_dependency_of_the_project():
    python, pins = lock.read_lock()
    assert re.fullmatch(r"3\.\d+", python)
    assert "torch" in pins and "+" not in pins["torch"]
    # every requirement of the package and its extras is pinned
    for req in metadata.requires("aircraftverse") or []:
        name = re.sub(r"[-_.]+", "-", re.match(r"[A-Za-z0-9._-]+", req).group(0).lower())
        assert name == "aircraftverse" or name in pins, f"{name} ({req}) is not in requirements.lock"


def test_the_installed_chain_packages_are_the_locked_ones():
    from aircraftverse.pipeline.provenance import PACKAGES

    python, pins = lock.read_lock()
    if python != ".".join(map(str, sys.version_info[:2])):
        pytest.skip(f"the lock is for Python {python}: this environment was installed without it")
    wrong = []
    for name in PACKAGES:
        try:
            have = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
        key = re.sub(r"[-_.]+", "-", name.lower())
        if pins.get(key) != have:
            wrong.append(f"{name} {have} (locked {pins.get(key)})")
    assert not wrong, f"not the locked versions (run make setup): {wrong}"


def test_lock_text_from_pip_freeze(tmp_path):
    text = lock.lock_text("numpy==2.4.6\nTorch==2.13.0+cpu\naircraftverse==0.1.0\n\nSciPy==1.17.1\n", "3.11")
    assert text.splitlines()[0] == "# python 3.11"
    assert [ln for ln in text.splitlines() if not ln.startswith("#")] == ["numpy==2.4.6", "SciPy==1.17.1",
                                                                          "Torch==2.13.0"]
    with pytest.raises(ValueError, match="NAME==VERSION"):
        lock.lock_text("numpy @ file:///tmp/numpy.whl\n", "3.11")
    path = tmp_path / "requirements.lock"
    path.write_text(text)
    assert lock.read_lock(path) == ("3.11", {"numpy": "2.4.6", "scipy": "1.17.1", "torch": "2.13.0"})
    assert lock.constraint_args("3.11", path) == f"-c {path}"


def test_another_python_installs_without_the_lock(tmp_path, capsys):
    path = tmp_path / "requirements.lock"
    path.write_text(lock.lock_text("numpy==2.4.6\n", "3.11"))
    assert lock.constraint_args("3.12", path) == ""
    assert "made for Python 3.11, this is 3.12" in capsys.readouterr().err
    assert lock.constraint_args("3.11", tmp_path / "missing.lock") == ""
    bad = tmp_path / "bad.lock"
    bad.write_text("numpy>=2\n")
    with pytest.raises(ValueError, match="bad.lock:1: expected NAME==VERSION"):
        lock.read_lock(bad)
