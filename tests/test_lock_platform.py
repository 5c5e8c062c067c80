"""`make` stops at once, with what to run instead, where requirements.lock cannot install (another Python or
platform), and the check reads the lock's Python and platform from the same Makefile variables as `make lock`."""

from __future__ import annotations

import os
import platform
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "check_lock_platform.py"
MAKEFILE = ROOT / "Makefile"

HERE_PYTHON = f"{sys.version_info[0]}.{sys.version_info[1]}"
HERE_ARCH = {"amd64": "x86_64", "arm64": "aarch64"}.get(platform.machine().lower(), platform.machine().lower())
OTHER_ARCH = "aarch64" if HERE_ARCH == "x86_64" else "x86_64"
_libc = os.confstr("CS_GNU_LIBC_VERSION") if hasattr(os, "confstr") else None
IS_GLIBC_LINUX = sys.platform.startswith("linux") and bool(_libc and _libc.startswith("glibc "))
only_glibc_linux = pytest.mark.skipif(not IS_GLIBC_LINUX, reason="needs CPython on glibc Linux to match")


def check(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True, timeout=30, cwd=ROOT)


def make_variable(text, name):
    """The value of NAME := VALUE, which must be set exactly once."""
    values = re.findall(rf"^{name}\s*:=\s*(\S+)\s*$", text, re.MULTILINE)
    assert len(values) == 1, f"{name} must be set once with :=, found {values}"
    return values[0]


def recipe(text, target):
    """The recipe lines of TARGET (continuation lines joined)."""
    m = re.search(rf"^{re.escape(target)}:[^\n]*\n((?:\t[^\n]*\n)+)", text.replace("\\\n", " "), re.MULTILINE)
    assert m, f"no rule for {target}"
    return [line.strip() for line in m.group(1).splitlines()]


@only_glibc_linux
def test_passes_silently_where_the_interpreter_matches():
    r = check("--python", HERE_PYTHON, "--platform", f"{HERE_ARCH}-manylinux_2_17")
    assert (r.returncode, r.stdout, r.stderr) == (0, "", "")
    r = check("--python", HERE_PYTHON, "--platform", f"{HERE_ARCH}-unknown-linux-gnu", "--venv", ".venv")
    assert (r.returncode, r.stderr) == (0, "")


def test_another_python_says_what_the_lock_supports_what_was_found_and_what_to_run():
    r = check("--python", "3.99", "--platform", f"{HERE_ARCH}-manylinux_2_28", "--goal", "test")
    assert r.returncode == 1 and r.stdout == ""
    err = r.stderr
    assert f"installs only on CPython 3.99, Linux {HERE_ARCH}, glibc >= 2.28 ({HERE_ARCH}-manylinux_2_28)" in err
    assert sys.executable in err and platform.python_version() in err
    assert f"it is Python {HERE_PYTHON}, not 3.99" in err
    assert "pip install -e '.[test,rl,learn,mujoco]' --extra-index-url https://download.pytorch.org/whl/cpu" in err
    assert "requires-python >=" in err  # read from pyproject.toml
    assert "not of the locked set" in err and "scoop_gym.provenance" in err
    assert "make SKIP_LOCK_CHECK=1 test" in err
    if IS_GLIBC_LINUX:  # the platform is right, so another Python here will do
        assert "make PYTHON=python3.99 test" in err and "rm -rf" not in err


@only_glibc_linux
def test_an_existing_venv_of_another_python_must_be_removed_first():
    r = check("--python", "3.99", "--platform", f"{HERE_ARCH}-manylinux_2_28", "--goal", "run", "--venv", ".v")
    assert r.returncode == 1
    assert "The Python of the existing .v," in r.stderr and "rm -rf .v && make PYTHON=python3.99 run" in r.stderr


def test_another_platform_offers_no_other_python_only_an_environment_of_your_own():
    r = check("--python", HERE_PYTHON, "--platform", f"{OTHER_ARCH}-manylinux_2_28")
    assert r.returncode == 1
    assert f"Linux {OTHER_ARCH}" in r.stderr and f"not {OTHER_ARCH}" in r.stderr
    assert "make PYTHON=" not in r.stderr and "pip install -e" in r.stderr


@only_glibc_linux
def test_too_old_a_glibc_is_named():
    r = check("--python", HERE_PYTHON, "--platform", f"{HERE_ARCH}-manylinux_2_999")
    assert r.returncode == 1 and "older than 2.999" in r.stderr


@pytest.mark.parametrize(
    ("python", "plat"), [("3.11", "sparc-solaris"), ("3.11", "macos"), ("3", "x86_64-manylinux_2_28")]
)
def test_an_unknown_lock_spec_is_a_usage_error_not_a_verdict(python, plat):
    r = check("--python", python, "--platform", plat)
    assert r.returncode == 2 and "error:" in r.stderr


def test_make_lock_and_the_check_share_the_lock_python_and_platform():
    text = MAKEFILE.read_text()
    lock_python = make_variable(text, "LOCK_PYTHON")
    lock_platform = make_variable(text, "LOCK_PLATFORM")
    # `make lock` resolves for them, and only through the variables (no second copy of the values)
    lock = " ".join(recipe(text, "lock"))
    assert "--python-version $(LOCK_PYTHON)" in lock and "--python-platform $(LOCK_PLATFORM)" in lock
    assert lock_python not in lock and lock_platform not in lock
    # the check is handed the same variables ...
    check_def = re.search(r"^check_lock\s*=(.*)$", text.replace("\\\n", " "), re.MULTILINE)
    assert check_def, "no check_lock definition"
    assert "scripts/check_lock_platform.py" in check_def.group(1)
    assert "--python $(LOCK_PYTHON)" in check_def.group(1) and "--platform $(LOCK_PLATFORM)" in check_def.group(1)
    # ... and runs first: with $(PYTHON) before the venv is made, with the venv's python before pip installs
    venv, stamp = recipe(text, "$(BIN)/python"), recipe(text, "$(STAMP)")
    assert venv[0] == "$(call check_lock,$(PYTHON))" and "-m venv" in venv[1]
    assert stamp[0].startswith("$(call check_lock,$(BIN)/python") and "pip install" in stamp[1]
    # and the script understands the values (exit 2 would be a usage error)
    assert check("--python", lock_python, "--platform", lock_platform).returncode in (0, 1)


@pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
def test_make_stops_before_creating_the_venv(tmp_path):
    venv = tmp_path / "venv"
    run = ["make", "-C", str(ROOT), f"VENV={venv}", f"PYTHON={sys.executable}", "LOCK_PYTHON=3.99", "install"]
    r = subprocess.run(run, capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "installs only on CPython 3.99" in r.stderr
    assert not venv.exists()
    # SKIP_LOCK_CHECK=1 leaves the check out (dry run: nothing is made)
    r = subprocess.run([*run[:-1], "SKIP_LOCK_CHECK=1", "-n", "install"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "check_lock_platform" not in r.stdout and "-m venv" in r.stdout
    assert not venv.exists()
