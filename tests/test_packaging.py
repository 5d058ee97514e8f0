"""The package as users get it: a wheel built from this tree, installed into a clean venv.

Packaging mistakes (a module or data file left out of the wheel, a missing dependency, a
broken entry point, the typing marker missing) pass every other test, which imports the
source tree; they fail here. The wheel's dependencies are installed from the package index
at the versions of ``requirements/constraints.txt``, as ``make`` installs them.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import iapf

ROOT = Path(__file__).resolve().parents[1]
CONSTRAINTS = ROOT / "requirements" / "constraints.txt"


def run(cmd: list[str], **kw: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600, **kw)  # type: ignore[call-overload]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    dist = tmp_path_factory.mktemp("dist")
    # the venv's pinned setuptools builds it: no download, the same backend every time
    res = run(
        [sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation"]
        + ["--wheel-dir", str(dist), str(ROOT)]
    )
    assert res.returncode == 0, res.stderr
    (whl,) = dist.glob("iapf-*.whl")
    return whl


def test_wheel_holds_the_package_its_marker_and_licence(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "iapf/py.typed" in names
    # the DynaBARN worlds the dynabarn suite drives, with their licence and README
    for f in ("worlds.csv", "keyframes.csv", "walls.csv", "LICENSE", "README.md"):
        assert f"iapf/data/dynabarn/{f}" in names, f
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
    # every module of the source tree is in the wheel, and nothing from tests or bench
    source = {p.relative_to(ROOT / "src").as_posix() for p in (ROOT / "src" / "iapf").rglob("*.py")}
    assert source <= names, sorted(source - names)[:5]
    assert not any(n.startswith(("tests/", "bench/")) for n in names)


def test_wheel_installs_into_a_clean_venv_and_runs(wheel: Path, tmp_path: Path) -> None:
    venv = tmp_path / "venv"
    assert run([sys.executable, "-m", "venv", "--without-pip", str(venv)]).returncode == 0
    python = venv / "bin" / "python"
    env = {**os.environ, "PIP_CONSTRAINT": str(CONSTRAINTS)}
    env.pop("PYTHONPATH", None)
    res = run(
        [sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet", str(wheel)],
        env=env,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba-cache")
    iapf_cmd = str(venv / "bin" / "iapf")

    version = run([iapf_cmd, "--version"], env=env, cwd=tmp_path)
    assert version.returncode == 0, version.stderr
    assert version.stdout.split() == ["iapf", iapf.__version__]

    where = run([str(python), "-c", "import iapf; print(iapf.__file__)"], env=env, cwd=tmp_path)
    installed = Path(where.stdout.strip()).parent
    assert installed.is_relative_to(venv), installed  # the wheel's copy, not this tree
    assert (installed / "py.typed").is_file()

    # A* alone: the installed kernels compile and the packaged scenario loads (the field's
    # kernels are the same files, compiled in every other test)
    plan = run(
        [iapf_cmd, "plan", "--scenario", "indoor", "--method", "astar", "--json"],
        env=env,
        cwd=tmp_path,
    )
    assert plan.returncode == 0, plan.stderr
    out = json.loads(plan.stdout)
    assert out["status"] == "reached"
    assert len(out["path"]) == out["steps"] + 1
