"""The layers of ridelab and the absence of import cycles (pyproject.toml, [tool.importlinter]).

Both checks run on the source tree in a fresh process, against this checkout's ``src`` (or
a copy of it with one import added, to show that each check can fail).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ROOT / "src"
LINT_IMPORTS = Path(sys.executable).with_name("lint-imports")

# the modules of the package, each with the modules it imports directly or not (grimp: every
# import, a function-level one too), printed as the groups of modules that import each other
CYCLES = """
import json, grimp
graph = grimp.build_graph("ridelab", cache_dir=None)
upstream = {m: graph.find_upstream_modules(m) for m in graph.modules}
groups = {
    frozenset({m} | {o for o in up if m in upstream[o]}) for m, up in upstream.items()
}
print(json.dumps(sorted(sorted(g) for g in groups if len(g) > 1)))
"""


def _env(source: Path) -> dict[str, str]:
    # the source tree to check goes first, before an installed ridelab
    path = os.pathsep.join([str(source), os.environ.get("PYTHONPATH", "")])
    return {**os.environ, "PYTHONPATH": path}


def _lint_imports(source: Path, config: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(LINT_IMPORTS), "--no-cache", "--no-logo", str(config)],
        cwd=config.parent,
        env=_env(source),
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def _cycles(source: Path) -> list[list[str]]:
    done = subprocess.run(
        [sys.executable, "-c", CYCLES],
        env=_env(source),
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    return json.loads(done.stdout)


@pytest.fixture
def copy(tmp_path: Path) -> Path:
    """A copy of the source tree and of pyproject.toml (the contracts), in ``tmp_path``."""
    shutil.copytree(
        SOURCE / "ridelab", tmp_path / "ridelab", ignore=shutil.ignore_patterns("__pycache__")
    )
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    return tmp_path


def _append(path: Path, line: str) -> None:
    path.write_text(path.read_text(encoding="utf-8") + f"\n{line}\n", encoding="utf-8")


def test_the_layer_contracts_are_kept() -> None:
    done = _lint_imports(SOURCE, ROOT / "pyproject.toml")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "kept, 0 broken." in done.stdout


def test_an_upward_import_breaks_the_layers(copy: Path) -> None:
    # the bottom layer importing an analysis: a model that knows its own modes
    _append(copy / "ridelab" / "models" / "_vehicle.py", "from ..analysis import _modal")
    done = _lint_imports(copy, copy / "pyproject.toml")
    assert done.returncode == 1, done.stdout + done.stderr
    assert "ridelab layers: cli, report, design and plotting" in done.stdout
    assert "ridelab.models is not allowed to import ridelab.analysis" in done.stdout
    assert "ridelab.models._vehicle -> ridelab.analysis._modal" in done.stdout


def test_an_import_of_the_top_level_namespace_breaks_the_contract(copy: Path) -> None:
    _append(copy / "ridelab" / "roads" / "_spec.py", "from .. import __version__")
    done = _lint_imports(copy, copy / "pyproject.toml")
    assert done.returncode == 1, done.stdout + done.stderr
    assert "ridelab.roads._spec is not allowed to import ridelab" in done.stdout


def test_no_module_imports_itself_through_others() -> None:
    assert _cycles(SOURCE) == []


def test_the_cycle_check_finds_a_cycle(copy: Path) -> None:
    # _files imports _linear (and others that do); the reverse closes a cycle
    _append(copy / "ridelab" / "models" / "_linear.py", "from . import _files")
    (group,) = _cycles(copy)
    assert {"ridelab.models._files", "ridelab.models._linear"} <= set(group)
    done = _lint_imports(copy, copy / "pyproject.toml")
    assert done.returncode == 1, done.stdout + done.stderr
    assert "No cycles are allowed in ridelab.models." in done.stdout
