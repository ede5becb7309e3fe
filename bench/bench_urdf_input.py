"""URDF input at its bounds: time and peak memory of `robotspec validate` on generated URDFs, this tree
beside a baseline checkout in the same run.

    python bench/bench_urdf_input.py [BASELINE]

BASELINE is an earlier checkout's root (`git archive REV robotspec | tar -x -C /tmp/base`), imported
through PYTHONPATH by the same interpreter. The files, written to a temporary folder:

- deep: 1,000,000 nested <g> in a visual (7 MB);
- wide: 5,000,000 sibling <g/> in a visual (20 MB);
- chain: 1,000 revolute joints with inertials (320 kB);
- chain-5000: 5,000 of them (1.6 MB), whose spec text is over the 1,000,000-byte bound of a spec file.

Each figure: wall time and the child's peak resident memory (getrusage), one run each (the
baseline's deep and wide runs take tens of seconds); the exit status says loaded (0) or refused (2).
"""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
INERTIAL = '<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>'


def chain(n: int) -> str:
    parts = ['<robot name="long">', '<link name="l0"/>']
    for i in range(1, n + 1):
        parts.append(f'<link name="l{i}">{INERTIAL}</link>')
        parts.append(f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
                     '<origin xyz="0.1 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
                     '</joint>')
    return "\n".join(parts + ["</robot>"])


FILES = {
    "deep": lambda: '<robot name="d"><link name="a"><visual>' + "<g>" * 1_000_000 + "</g>" * 1_000_000
    + "</visual></link></robot>",
    "wide": lambda: '<robot name="w"><link name="a"><visual>' + "<g/>" * 5_000_000 + "</visual></link></robot>",
    "chain": lambda: chain(1000),
    "chain-5000": lambda: chain(5000),
}


def run(tree: pathlib.Path, path: pathlib.Path) -> tuple[float, float, int]:
    """(seconds, peak MB, exit status) of `robotspec validate PATH` with ``tree`` first on the path."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    start = time.perf_counter()
    child = subprocess.Popen([sys.executable, "-m", "robotspec", "validate", str(path)], env=env, cwd=path.parent,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)   # cwd: not this tree's package
    _, status, usage = os.wait4(child.pid, 0)
    return time.perf_counter() - start, usage.ru_maxrss / 1024, os.waitstatus_to_exitcode(status)


def main() -> None:
    trees = {"this tree": ROOT}
    if len(sys.argv) > 1:
        trees["baseline"] = pathlib.Path(sys.argv[1]).resolve()
    with tempfile.TemporaryDirectory() as tmp:
        print(f"| file | size | {' | '.join(trees)} |")
        print("|---|---|" + "---|" * len(trees))
        for name, make in FILES.items():
            path = pathlib.Path(tmp) / f"{name}.urdf"
            path.write_text(make())
            cells = []
            for tree in trees.values():
                seconds, megabytes, status = run(tree, path)
                cells.append(f"{seconds:.1f} s, {megabytes:.0f} MB, exit {status}")
            print(f"| {name} | {path.stat().st_size / 1e6:.1f} MB | {' | '.join(cells)} |", flush=True)
    print(f"load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
