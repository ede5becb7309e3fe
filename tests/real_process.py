"""robotspec run as a user runs it: a real process with a real stdout encoding.

Output to StringIO never encodes, so a name no encoding can write, or one the
terminal's encoding cannot, crashes only a real process. Every test here runs
with PYTHONIOENCODING unset (the locale's encoding) and with ``ascii``
(:data:`ENCODINGS`).

- :func:`robotspec`: one ``python -m robotspec ...`` process;
- :func:`run_many`: one driver process that runs many commands through
  ``robotspec.cli.main`` in turn (the imports paid once), each command's stdout
  and stderr captured through text streams of the process's own encodings and
  error handlers, so that what cannot be encoded fails as it would on the real
  streams.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
ENCODINGS = (None, "ascii")  # PYTHONIOENCODING unset, and set to ascii


def environment(encoding: str | None) -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    env.pop("PYTHONIOENCODING", None)
    if encoding is not None:
        env["PYTHONIOENCODING"] = encoding
    return env


def robotspec(*args, encoding: str | None, cwd=None, timeout: float = 120, preexec_fn=None) -> subprocess.CompletedProcess:
    """``robotspec ARGS`` in its own process; stdout and stderr decoded leniently for the checks."""
    done = subprocess.run([sys.executable, "-m", "robotspec", *map(str, args)], cwd=cwd, env=environment(encoding),
                          capture_output=True, timeout=timeout, preexec_fn=preexec_fn)
    return subprocess.CompletedProcess(done.args, done.returncode, done.stdout.decode("utf-8", "replace"),
                                       done.stderr.decode("utf-8", "replace"))


DRIVER = r"""
import io, json, sys, traceback
from robotspec.cli import main

def stream():
    return io.TextIOWrapper(io.BytesIO(), encoding=sys.__stdout__.encoding, errors=sys.__stdout__.errors)

def run(command):
    out, err = stream(), stream()
    sys.stdout, sys.stderr = out, err
    status = 0
    try:
        main(command)
    except SystemExit as exc:
        status = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except BaseException:
        status = "crash"
        err.write(traceback.format_exc().encode("ascii", "backslashreplace").decode())
    finally:
        sys.stdout, sys.stderr = sys.__stdout__, sys.__stderr__
    texts = []
    for s in (out, err):
        s.flush()
        texts.append(s.buffer.getvalue().decode(sys.__stdout__.encoding, "replace"))
    return {"command": command, "status": status, "stdout": texts[0], "stderr": texts[1]}

commands = json.loads(sys.stdin.read())
print(json.dumps([run(command) for command in commands]))
"""


def run_many(commands: list[list[str]], encoding: str | None, cwd=None, timeout: float = 240) -> list[dict]:
    """[{command, status, stdout, stderr}] of each command, run in turn in one driver process."""
    done = subprocess.run([sys.executable, "-c", DRIVER], input=json.dumps([[str(a) for a in c] for c in commands]),
                          cwd=cwd, env=environment(encoding), capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, f"the driver itself failed:\n{done.stderr[-3000:]}"
    return json.loads(done.stdout.splitlines()[-1])


TWO_LINK = """robotspec: 1
name: two-link
convention: standard
parameters:
  l1: 1.0
links:
  - {name: upper, joint: revolute, variable: q1, a: l1, mass: 1, com: [-0.5, 0, 0],
     inertia: {ixx: 0.01, iyy: 0.1, izz: 0.1}, limits: [-3, 3], velocity_limit: 2}
  - {name: lower, joint: revolute, variable: q2, a: 0.7, mass: 1.5, com: [-0.3, 0, 0],
     inertia: {ixx: 0.01, iyy: 0.08, izz: 0.08}, limits: [-3, 3], velocity_limit: 2}
configurations:
  home: [0.3, 0.5]
  other: [0.6, -0.4]
"""


def two_link(folder: pathlib.Path, replace: dict[str, str] | None = None, name: str = "two-link.yaml") -> pathlib.Path:
    """A two-link arm with every value known, written into ``folder`` (``replace``: {text: new text})."""
    text = TWO_LINK
    for old, new in (replace or {}).items():
        text = text.replace(old, new)
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path
