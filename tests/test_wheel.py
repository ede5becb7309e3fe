"""The package as users get it: a wheel built from the project's files, installed without -e.

The wheel is built from a copy of the tracked files (``python -m build --wheel
--no-isolation``), so nothing of this checkout's editable install or build folders
leaks in; it must hold every module and data file of the source package; it is then
installed with pip (``--no-deps``) into a fresh virtual environment whose only other
path is the test environment's site-packages (for numpy, sympy, ...: the dependencies,
not robotspec), and its console script runs ``--help``, ``fk`` and ``dynamics`` from a
folder outside the source tree.
"""

from __future__ import annotations

import os
import pathlib
import shutil
import subprocess
import sys
import sysconfig
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
SPEC = """\
robotspec: 1
name: wheel-2r
convention: standard
parameters: {l1: 0.5, l2: 0.4, m1: 1.0, m2: 0.8}
links:
  - {joint: revolute, a: l1, mass: m1, com: [-0.25, 0, 0]}
  - {joint: revolute, a: l2, mass: m2, com: [-0.2, 0, 0]}
"""


def _tracked_files() -> list[str]:
    out = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z"], capture_output=True, check=True).stdout
    return [name for name in out.decode().split("\0") if name]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> pathlib.Path:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("needs the git checkout to list the project's files")
    source = tmp_path_factory.mktemp("source")
    for name in _tracked_files():
        target = source / name
        target.parent.mkdir(parents=True, exist_ok=True)
        if (ROOT / name).is_file():
            shutil.copy2(ROOT / name, target)
    out = tmp_path_factory.mktemp("dist")
    subprocess.run([sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir", str(out), str(source)],
                   check=True, capture_output=True)
    (built,) = out.glob("robotspec-*.whl")
    return built


def test_the_wheel_holds_every_module_of_the_package(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    expected = {str(path.relative_to(ROOT)) for path in (ROOT / "robotspec").rglob("*.py")
                if "__pycache__" not in path.parts}
    assert expected - names == set()
    assert any(name.endswith("LICENSE") for name in names)


def test_the_installed_wheel_runs_without_the_source_tree(wheel, tmp_path):
    environment = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(environment)], check=True, capture_output=True)
    python = environment / "bin" / "python"
    site = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, check=True).stdout.strip()
    # the dependencies (not robotspec: this venv's editable finder is a .pth, not read from an added path)
    pathlib.Path(site, "dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([str(python), "-m", "pip", "install", "-q", "--no-deps", "--no-index", str(wheel)],
                   check=True, capture_output=True)
    work = tmp_path / "work"
    work.mkdir()
    (work / "wheel-2r.yaml").write_text(SPEC)
    env = {key: value for key, value in os.environ.items() if key not in ("PYTHONPATH", "PYTHONHOME")}
    script = environment / "bin" / "robotspec"

    def run(*arguments) -> str:
        result = subprocess.run([str(script), *arguments], cwd=work, env=env, capture_output=True, text=True,
                                timeout=300)
        assert result.returncode == 0, result.stderr[-2000:]
        return result.stdout

    where = subprocess.run([str(python), "-c", "import robotspec; print(robotspec.__file__)"], cwd=work, env=env,
                           capture_output=True, text=True, check=True).stdout.strip()
    assert where.startswith(site), where
    assert "fk" in run("--help")
    fk = run("fk", "wheel-2r.yaml", "--at", "0,0", "--format", "json")
    assert '"end_effector"' in fk
    # the end effector at q = 0 lies at x = l1 + l2 = 0.9
    assert "0.9" in fk
    dynamics = run("dynamics", "wheel-2r.yaml", "--at", "0,0", "--qd", "0,0", "--qdd", "0,0", "--format", "json")
    assert '"tau"' in dynamics


def test_the_wheel_holds_the_simulate_c_loop(wheel):
    """robotspec/simulate/native_loop.c is compiled at run time (pyproject's package-data)."""
    assert "robotspec/simulate/native_loop.c" in zipfile.ZipFile(wheel).namelist()
