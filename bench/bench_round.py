"""The numbers a round must not make worse, for this tree beside a baseline checkout, same run.

    git worktree add --detach /tmp/base REV      # the baseline: any earlier revision
    python bench/bench_round.py /tmp/base

For each tree (the baseline's package imported through PYTHONPATH, with this
interpreter, so both run on the same Python and libraries), best of REPEAT:

- whole commands as a user runs them (CPU time of the child, user + system, start-up
  included): `dynamics` of the symbolic PUMA 560, `singular` of the Panda, a
  100,000-step PUMA `sweep` to .rrd, `ik` of the PUMA, `robotspec --help`;
- in process (CPU time): the symbolic PUMA's equations of motion
  (robotspec.dynamics.lagrange.equations_of_motion);
- codegen operation counts (tau, M, g of the symbolic PUMA baked; tau of Corke's
  PUMA), deterministic, so one run;
- whether `import robotspec.cli` loads sympy or rerun (the --help budget).

Issue 11 ("Numbers that must not get worse") names these figures.
"""

from __future__ import annotations

import os
import pathlib
import resource
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
REPEAT = 3

COMMANDS = {
    "dynamics puma560-symbolic": ["dynamics", "specs/puma560-symbolic.yaml"],
    "singular panda": ["singular", "specs/panda.yaml"],
    "sweep puma560, 100,000 steps": ["sweep", "specs/puma560.yaml", "--joint", "q2", "--steps", "100000",
                                     "-o", "{tmp}/sweep.rrd"],
    "ik puma560": ["ik", "specs/puma560.yaml"],
    "--help": ["--help"],
}

IN_PROCESS = """
import time
from robotspec.spec.loader import load_spec
from robotspec.dynamics.lagrange import equations_of_motion
spec = load_spec("specs/puma560-symbolic.yaml")
best = float("inf")
for _ in range({repeat}):
    start = time.process_time()
    equations_of_motion(spec)
    best = min(best, time.process_time() - start)
print(best)
"""

COUNTS = """
from robotspec.spec.loader import load_spec
from robotspec.codegen.generate import code_model
symbolic = code_model(load_spec("specs/puma560-symbolic.yaml"), ("tau", "M", "g"), overrides=None,
                      parameters="argument").stats()
corke = code_model(load_spec("specs/puma560.yaml"), ("tau",)).stats()
print(symbolic["tau"]["total"], symbolic["M"]["total"], symbolic["g"]["total"], corke["tau"]["total"])
"""

IMPORTS = """
import sys
import robotspec.cli
print(" ".join(name for name in ("sympy", "rerun", "numpy", "symengine") if name in sys.modules) or "none")
"""


def environment(tree: pathlib.Path) -> dict:
    return {**os.environ, "PYTHONPATH": str(tree)}


def child_cpu(arguments, tree: pathlib.Path) -> float:
    """CPU seconds (user + system) of one child process run in ``tree``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(arguments, cwd=tree, env=environment(tree), check=True, capture_output=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def python(code: str, tree: pathlib.Path) -> str:
    result = subprocess.run([sys.executable, "-c", code], cwd=tree, env=environment(tree), check=True,
                            capture_output=True, text=True)
    return result.stdout.strip()


def figures(tree: pathlib.Path) -> dict:
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for label, arguments in COMMANDS.items():
            command = [sys.executable, "-m", "robotspec", *(a.format(tmp=tmp) for a in arguments)]
            out[label] = min(child_cpu(command, tree) for _ in range(REPEAT))
    out["equations of motion, symbolic PUMA, in process"] = float(python(IN_PROCESS.format(repeat=REPEAT), tree))
    out["op counts: symbolic PUMA tau / M / g, Corke tau"] = " / ".join(python(COUNTS, tree).split())
    out["modules loaded by import robotspec.cli"] = python(IMPORTS, tree)
    return out


def main() -> None:
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    baseline = pathlib.Path(sys.argv[1]).resolve()
    before, after = figures(baseline), figures(ROOT)
    print(f"| figure | baseline ({baseline.name}) | this tree |")
    print("|---|---|---|")
    for label in before:
        a, b = before[label], after[label]
        show = (lambda v: f"{v:.2f} s") if isinstance(a, float) else str
        print(f"| {label} | {show(a)} | {show(b)} |")


if __name__ == "__main__":
    main()
