"""Shared fixtures: run the CLI in-process, write small specs, find the shipped specs."""

from __future__ import annotations

import os

# The suite's workers (pytest-xdist) already fill the cores: BLAS threads on top of them only
# contend (bench/README.md, identification's BLAS figures). Set before numpy loads; the processes
# the tests start inherit it.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import pathlib  # noqa: E402
import textwrap

import pytest

from robotspec.cli import main

ROOT = pathlib.Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs"
ALL_SPECS = sorted(SPECS.glob("*.yaml"))


class CliResult:
    def __init__(self, status: int, stdout: str, stderr: str):
        self.status, self.stdout, self.stderr = status, stdout, stderr

    def __repr__(self) -> str:
        return f"CliResult(status={self.status}, stdout={self.stdout[:200]!r}, stderr={self.stderr[:400]!r})"


@pytest.fixture
def cli(capsys):
    """cli('fk', path, ...) -> CliResult, through robotspec.cli.main as a user runs it."""
    def run(*args) -> CliResult:
        capsys.readouterr()
        try:
            main([str(a) for a in args])
            status = 0
        except SystemExit as exc:
            status = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        captured = capsys.readouterr()
        return CliResult(status, captured.out, captured.err)
    return run


@pytest.fixture
def write_spec(tmp_path):
    """write_spec(text, name='spec.yaml') -> path of a dedented spec file."""
    def write(text: str, name: str = "spec.yaml") -> pathlib.Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text).lstrip("\n"))
        return path
    return write
