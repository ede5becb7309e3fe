"""Every command on every spec of tests/data/hostile/: exit 0 or 2, never a traceback, never a hang.

Each spec's first line says what it must give: ``# expect: ok`` (it loads and
every command exits 0 or 2), or ``# expect: [LINE:COL] FRAGMENT`` (every
command refuses it at load with that located message). A subprocess runs the
commands through ``robotspec.cli.main`` in turn, so a hang or a crash of the
interpreter is caught by the subprocess's timeout and exit status: one
subprocess per spec that loads (all the commands), one for all the specs that
are refused (the cheap commands; they stop at load), so that the imports are
paid a few times, not once per command.
"""

from __future__ import annotations

import json
import os
import pathlib
import re
import subprocess
import sys

import pytest

from conftest import ROOT

HOSTILE = ROOT / "tests" / "data" / "hostile"
SPECS = sorted(HOSTILE.glob("*.yaml"))
TIMEOUT = 120  # seconds for all the commands on one spec

DRIVER = r"""
import contextlib, io, json, os, sys, traceback
from robotspec.cli import main
from robotspec.spec.errors import SpecError
from robotspec.spec.loader import load_spec

def run(spec, tmp):
  try:
    n = load_spec(spec).n
    loads = True
  except SpecError:
    n, loads = 1, False
  zeros = ",".join(["0"] * n)
  half = ",".join(["0.5"] * n)
  commands = [["validate"], ["info"], ["fk"], ["fk", "--at", zeros], ["codegen", "--lang", "c", "-o", f"{tmp}/x.c"]]
  if loads:
      commands += [
          ["info", "-f", "json"], ["fk", "--at", half, "-f", "json"], ["jacobian", "--at", half], ["jacobian"],
          ["singular"], ["dynamics"], ["dynamics", "--at", half, "--qd", half, "--qdd", half, "-f", "json"],
          ["codegen", "--lang", "numpy", "-o", f"{tmp}/x_numpy.py"], ["codegen", "--lang", "python", "-o", f"{tmp}/x.py"],
          ["codegen", "--stats", "-f", "json"],
          ["sweep", "--samples", "5", "-q", "-o", f"{tmp}/x.rrd"], ["derive", "-o", f"{tmp}/derived"],
      ]
  results = []
  for command in commands:
      out, err = io.StringIO(), io.StringIO()
      status = 0
      with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
          try:
              main([command[0], spec, *command[1:]])
          except SystemExit as exc:
              status = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
          except BaseException:
              status = "crash"
              err.write(traceback.format_exc())
      results.append({"command": command, "status": status, "stdout": out.getvalue()[:2000],
                      "stderr": err.getvalue()})
  return {"loads": loads, "results": results}

tmp = sys.argv[1]
print(json.dumps({spec: run(spec, tmp) for spec in sys.argv[2:]}))
"""


def expectation(path: pathlib.Path) -> tuple[str | None, str | None]:
    """(LINE:COL or None, fragment) from the first line; (None, None) for ``ok``."""
    first = path.read_text(encoding="utf-8").splitlines()[0]
    match = re.fullmatch(r"# expect: (?:(\d+:\d+) )?(.*)", first)
    assert match, f"{path.name}: the first line must be '# expect: ok' or '# expect: [LINE:COL] FRAGMENT'"
    place, fragment = match.groups()
    return (None, None) if fragment == "ok" and place is None else (place, fragment)


def run_all(paths: list[pathlib.Path], tmp: pathlib.Path) -> dict:
    """{spec path: {"loads": bool, "results": [...]}} from one driver subprocess."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    done = subprocess.run([sys.executable, "-c", DRIVER, str(tmp), *map(str, paths)], cwd=tmp, env=env,
                          capture_output=True, text=True, timeout=TIMEOUT)
    assert done.returncode == 0, f"the driver itself failed on {[p.name for p in paths]}:\n{done.stderr[-3000:]}"
    return json.loads(done.stdout.splitlines()[-1])


REFUSED = [path for path in SPECS if expectation(path)[1] is not None]
LOADING = [path for path in SPECS if expectation(path)[1] is None]


@pytest.fixture(scope="module")
def refused_reports(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("refused")
    return tmp, run_all(REFUSED, tmp)


def test_the_corpus_covers_every_class():
    names = {path.stem for path in SPECS}
    for required in ("tag-int", "tag-float", "tag-bool", "tag-timestamp", "deep-flow", "deep-block",
                     "singular-values", "singular-configuration", "unsmooth", "power-tower", "unused-coordinate", "nfkc-parameters", "nfkc-expression",
                     "exp-tower", "expansion", "other-variable", "spring-unknown-link"):
        assert required in names


@pytest.mark.parametrize("path", LOADING, ids=[p.stem for p in LOADING])
def test_every_command_answers_or_refuses_a_spec_that_loads(path, tmp_path):
    check(path, run_all([path], tmp_path)[str(path)], tmp_path)


@pytest.mark.parametrize("path", REFUSED, ids=[p.stem for p in REFUSED])
def test_every_command_refuses_a_hostile_spec_at_its_place(path, refused_reports):
    tmp, reports = refused_reports
    check(path, reports[str(path)], tmp)


def check(path: pathlib.Path, report: dict, tmp_path: pathlib.Path) -> None:
    place, fragment = expectation(path)
    assert report["loads"] == (fragment is None), report["results"][0]
    for result in report["results"]:
        what = f"{path.name}: robotspec {' '.join(result['command'])}"
        assert result["status"] in (0, 2), f"{what} exited {result['status']}:\n{result['stderr'][-3000:]}"
        assert "Traceback" not in result["stderr"], f"{what}:\n{result['stderr'][-3000:]}"
        if result["status"] == 2:
            lines = result["stderr"].strip().splitlines()
            assert lines, what
            for line in lines:
                if "warning:" in line:
                    continue
                assert line.startswith(f"{path}:") and re.match(r"\d+:\d+: ", line[len(str(path)) + 1:]) \
                    or line.startswith("robotspec: error: "), f"{what}: unlocated message {line!r}"
        if fragment is not None:
            assert result["status"] == 2, what
            expected = f"{path}:{place}: " if place else f"{path}:"
            assert any(line.startswith(expected) and fragment in line for line in result["stderr"].splitlines()), \
                f"{what}: expected {expected}...{fragment}, got:\n{result['stderr']}"
    assert not (tmp_path / "PWNED").exists() and not (ROOT / "PWNED").exists()
