"""The package's shape: each engine behind its own package, no import cycle, no oversized module, and the MuJoCo
engine working with PyBullet absent."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "scoop_gym"
MAX_MODULE_LINES = 900
ENGINE_HOMES = {"pybullet": "scoop_gym.sim.bullet", "pybullet_utils": "scoop_gym.sim.bullet",
                "mujoco": "scoop_gym.sim.mujoco"}


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _imports(path: Path, name: str, modules=()) -> list[tuple[str, int]]:
    """Every module ``path`` imports (at the top or inside a function), absolute, with its line.

    ``from package import module`` counts as an import of ``package.module`` alone when it is one of
    ``modules``: the package is being initialized already, and what is used is the module."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            submodules = [f"{base}.{alias.name}" for alias in node.names if f"{base}.{alias.name}" in modules]
            if len(submodules) < len(node.names):  # names defined in the module ``base`` itself
                found.append((base, node.lineno))
            found += [(module, node.lineno) for module in submodules]
    return found


def test_each_engine_is_imported_only_inside_its_own_package():
    misplaced = []
    for name, path in _modules().items():
        for module, line in _imports(path, name, modules=()):
            top = module.split(".")[0]
            home = ENGINE_HOMES.get(top)
            if home is not None and name != home and not name.startswith(home + "."):
                misplaced.append(f"{path.relative_to(ROOT)}:{line} imports {module}")
    assert not misplaced, "engine imports outside their package:\n" + "\n".join(misplaced)


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        for module, _ in _imports(path, name, modules):
            if module in modules and module != name:
                graph[name].add(module)
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` (a list of modules, first = last), or None."""
    state: dict[str, int] = {}  # 1: on the stack, 2: done
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycle_in_the_package():
    """Imports inside functions count too: a lazy import is still a dependency. A package's ``__init__``
    importing its own modules is the package, not a cycle, unless one of them imports the package back."""
    cycle = _cycle(_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_no_module_is_longer_than_the_limit():
    long = {str(p.relative_to(ROOT)): n for p in PACKAGE.rglob("*.py")
            if (n := len(p.read_text().splitlines())) > MAX_MODULE_LINES}
    assert not long, f"modules over {MAX_MODULE_LINES} lines: {long}"


_NO_PYBULLET = textwrap.dedent("""
    import importlib.abc, sys

    class NoPyBullet(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in ("pybullet", "pybullet_utils", "pybullet_data"):
                raise ModuleNotFoundError(f"No module named {name!r} (blocked by the test)", name=name)
            return None

    sys.meta_path.insert(0, NoPyBullet())
""")


def _run_without_pybullet(code: str, tmp_path: Path) -> subprocess.CompletedProcess:
    script = tmp_path / "run.py"
    script.write_text(_NO_PYBULLET + textwrap.dedent(code))
    env = {**os.environ, "SCOOP_GYM_CACHE": str(tmp_path / "cache")}
    return subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=env, cwd=tmp_path,
                          timeout=600)


def test_the_mujoco_engine_runs_without_pybullet(tmp_path):
    """The reference grasp on a built-in concave object (its parts ship), evaluate --engine mujoco and
    ScoopSelect-v0 on MuJoCo, all in a process where importing PyBullet fails."""
    pytest.importorskip("mujoco")
    out = tmp_path / "eval" / "results.json"
    result = _run_without_pybullet(f"""
        import gymnasium as gym
        import numpy as np

        import scoop_gym
        from scoop_gym import ScoopGraspController
        from scoop_gym.cli import main

        try:
            import pybullet  # noqa: F401
        except ModuleNotFoundError:
            pass
        else:
            raise SystemExit("the test failed to block pybullet")

        env = gym.make("ScoopGrasp-v0", hand="ssg", scoop="OS", object="coffee_mug", engine="mujoco")
        obs, info = env.reset(seed=0)
        controller = ScoopGraspController(env.unwrapped.control_dt)
        steps = 0
        while True:
            obs, reward, terminated, truncated, info = env.step(controller(obs))
            steps += 1
            if terminated or truncated:
                break
        env.close()
        print("grasp", steps, info["phase"], info["failure_reason"])

        assert main(["evaluate", "--engine", "mujoco", "--hand", "ssg", "--scoops", "OS", "--objects", "tea_box",
                     "--trials", "1", "--wall-angles", "0.4", "--workers", "1", "--out", {str(out)!r}]) == 0

        select = gym.make("ScoopSelect-v0", hand="ssg", engine="mujoco")
        obs, info = select.reset(seed=0)
        obs, reward, terminated, truncated, info = select.step(select.action_space.sample())
        select.close()
        print("select", terminated, sorted(obs) if isinstance(obs, dict) else np.shape(obs))
        print("pybullet" in sys.modules)
    """, tmp_path)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    lines = result.stdout.strip().splitlines()
    assert lines[0].startswith("grasp ") and int(lines[0].split()[1]) > 10
    assert out.is_file() and "tea_box" in out.read_text()
    assert lines[-2].startswith("select True")
    assert lines[-1] == "False"  # nothing reached PyBullet


def test_the_pybullet_engine_asks_for_pybullet_when_it_is_missing(tmp_path):
    result = _run_without_pybullet("""
        import gymnasium as gym

        import scoop_gym

        try:
            gym.make("ScoopGrasp-v0", hand="ssg", object="tea_box")
        except ImportError as error:
            print(error)
    """, tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "engine='pybullet' needs PyBullet: pip install pybullet" in result.stdout


def test_a_cli_command_prints_no_pybullet_banner(tmp_path):
    """PyBullet's build banner (C, standard error) stays off a command's output."""
    result = subprocess.run([sys.executable, "-m", "scoop_gym.cli", "evaluate", "--hand", "ssg", "--scoops", "OS",
                             "--objects", "tea_box", "--trials", "1", "--wall-angles", "0.4", "--workers", "1",
                             "--out", str(tmp_path / "results.json")],
                            capture_output=True, text=True, timeout=600, cwd=tmp_path,
                            env={**os.environ, "SCOOP_GYM_CACHE": str(tmp_path / "cache")})
    assert result.returncode == 0, result.stderr[-3000:]
    assert "pybullet build time" not in result.stdout + result.stderr
    assert "argv[0]" not in result.stdout + result.stderr
