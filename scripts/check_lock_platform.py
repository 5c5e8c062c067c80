"""Can this interpreter install requirements.lock? Exit 0 if so; otherwise say why and what to run instead (exit 1).

``python scripts/check_lock_platform.py --python 3.11 --platform x86_64-manylinux_2_28 [--goal test] [--venv .venv]``

The lock is resolved (``make lock``, uv pip compile) for one Python and one platform, which the Makefile keeps
in LOCK_PYTHON and LOCK_PLATFORM and passes here; installed anywhere else, pip stops midway with an obscure
hash or resolution error. ``make`` runs this first, with the user's interpreter, before anything is installed:
so it uses only the standard library, and Python 3.6's syntax.
"""

import argparse
import os
import platform
import re
import shutil
import sys

# uv's --python-platform names this check understands: ARCH-manylinux_X_Y, ARCH-manylinux2014 (glibc 2.17),
# ARCH-unknown-linux-gnu (uv's default glibc for it: 2.17).
_MANYLINUX = re.compile(r"^([a-z0-9_]+)-(?:manylinux_(\d+)_(\d+)|manylinux(2014)|unknown-linux-gnu)$")
_ARCH_ALIASES = {"amd64": "x86_64", "x64": "x86_64", "arm64": "aarch64"}
# Without the lock: pyproject.toml's compatible ranges (ray left out; add it for the Ray backend where it has wheels).
FALLBACK_INSTALL = "pip install -e '.[test,rl,learn,mujoco]' --extra-index-url https://download.pytorch.org/whl/cpu"


def parse_platform(spec):
    """``(arch, (glibc major, minor))`` of a uv platform name; ValueError for one this check does not know."""
    m = _MANYLINUX.match(spec)
    if not m:
        raise ValueError(
            f"unsupported platform {spec!r}: expected ARCH-manylinux_X_Y, ARCH-manylinux2014 or ARCH-unknown-linux-gnu"
        )
    arch, major, minor = m.group(1), m.group(2), m.group(3)
    return arch, ((int(major), int(minor)) if major else (2, 17))


def current_arch():
    """The wheel architecture of this interpreter (a 32-bit Python on a 64-bit kernel is not x86_64)."""
    machine = platform.machine().lower()
    machine = _ARCH_ALIASES.get(machine, machine)
    if sys.maxsize <= 2**32:
        machine = {"x86_64": "i686", "aarch64": "armv8l"}.get(machine, machine)
    return machine


def current_glibc():
    """``(major, minor)`` of the C library's glibc, or None (musl, macOS, Windows)."""
    try:
        found = os.confstr("CS_GNU_LIBC_VERSION")  # "glibc 2.36"
    except (AttributeError, OSError, ValueError):
        found = None
    if not found:
        lib, version = platform.libc_ver()
        found = f"{lib} {version}" if lib == "glibc" else ""
    m = re.match(r"glibc (\d+)\.(\d+)", found or "")
    return (int(m.group(1)), int(m.group(2))) if m else None


def describe():
    """What this interpreter is, in words: ``CPython 3.12.1 on Linux x86_64, glibc 2.36``."""
    impl = platform.python_implementation()
    glibc = current_glibc()
    libc = f", glibc {glibc[0]}.{glibc[1]}" if glibc else (", not glibc" if sys.platform.startswith("linux") else "")
    return f"{impl} {platform.python_version()} on {platform.system() or sys.platform} {current_arch()}{libc}"


def mismatches(want_python, arch, want_glibc):
    """``(python_reasons, platform_reasons)``: what keeps this interpreter from installing the lock."""
    py, plat = [], []
    if sys.implementation.name != "cpython":
        py.append(f"it is {platform.python_implementation()}, not CPython")
    have = f"{sys.version_info[0]}.{sys.version_info[1]}"
    if have != want_python:
        py.append(f"it is Python {have}, not {want_python}")
    if not sys.platform.startswith("linux"):
        plat.append(f"it runs on {platform.system() or sys.platform}, not Linux")
    if current_arch() != arch:
        plat.append(f"it is built for {current_arch()}, not {arch}")
    if sys.platform.startswith("linux"):
        glibc = current_glibc()
        if glibc is None:
            plat.append("its C library is not glibc (musl?), which manylinux wheels need")
        elif glibc < want_glibc:
            plat.append(f"its glibc is {glibc[0]}.{glibc[1]}, older than {want_glibc[0]}.{want_glibc[1]}")
    return py, plat


def requires_python():
    """pyproject.toml's requires-python (``>=3.10``), read beside this script; "" where it cannot be read."""
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "pyproject.toml")
    try:
        with open(path, encoding="utf-8") as f:
            m = re.search(r'^requires-python\s*=\s*"([^"]+)"', f.read(), re.MULTILINE)
    except OSError:
        return ""
    return m.group(1) if m else ""


def message(args, arch, want_glibc, py, plat):
    goal = f" {args.goal.strip()}" if args.goal.strip() else ""
    whose = f"The Python of the existing {args.venv}" if args.venv else "This Python"
    glibc = f"{want_glibc[0]}.{want_glibc[1]}"
    lines = [
        f"{args.lock} installs only on CPython {args.python}, Linux {arch}, glibc >= {glibc} ({args.platform}).",
        f"{whose}, {sys.executable}, is {describe()}:",
        "  " + "; ".join(py + plat) + ".",
        "Nothing was installed. Instead:",
    ]
    if not plat:  # the platform is right: another interpreter on this machine will do
        found = shutil.which(f"python{args.python}")
        where = f"python{args.python} is {found}" if found else f"install it, e.g. `uv python install {args.python}`"
        fresh = f"rm -rf {args.venv} && " if args.venv else ""
        lines.append(f"  - with CPython {args.python} ({where}):")
        lines.append(f"        {fresh}make PYTHON=python{args.python}{goal}")
    ranges = requires_python()
    lines += [
        "  - in an environment of your own, install pyproject.toml's compatible ranges"
        + (f" (requires-python {ranges})" if ranges else "")
        + ";",
        "    the extra index gives torch's CPU build on Linux and Windows:",
        f"        {FALLBACK_INSTALL}",
        "    Figures from it are not of the locked set: scoop_gym.provenance records the identity of the",
        "    installed dependency set with every result (`scoop-gym --version` prints it), never mixing two sets.",
        f"  - to try the lock here anyway: make SKIP_LOCK_CHECK=1{goal}",
    ]
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--python", required=True, help="the lock's Python version, X.Y (LOCK_PYTHON)")
    parser.add_argument("--platform", required=True, help="the lock's uv platform name (LOCK_PLATFORM)")
    parser.add_argument("--lock", default="requirements.lock", help="the lock's file name, for the message")
    parser.add_argument("--goal", default="", help="the make goals to suggest running instead")
    parser.add_argument("--venv", default="", help="set when checking the python of an existing venv (DIR)")
    args = parser.parse_args(argv)
    if not re.match(r"^\d+\.\d+$", args.python):
        parser.error(f"--python must be X.Y, not {args.python!r}")
    try:
        arch, want_glibc = parse_platform(args.platform)
    except ValueError as e:
        parser.error(str(e))
    py, plat = mismatches(args.python, arch, want_glibc)
    if py or plat:
        print(message(args, arch, want_glibc, py, plat), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
