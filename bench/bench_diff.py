"""``robotspec diff`` of a large derived file with itself: this tree beside a baseline checkout.

    python bench/bench_diff.py [BASELINE]

Three documents of about 6 MB each, written into a temporary folder: an array of
300,000 decimals, 125,000 named 2 x 2 matrices (fk's ``{"name", "matrix"}`` list),
and a 4,000 x 100 matrix of expressions. Each is diffed with itself by
``python -m robotspec diff`` with this tree first on PYTHONPATH (and with BASELINE,
any earlier checkout, when given), and the named matrices also with a copy whose last
entry differs (equal documents are found equal at C speed; this row is the entry-by-entry
route); CPU time (user + system) of the best of 2 runs, a run cut at TIMEOUT seconds of
wall time. The work must be linear in the file's size: before issue 24 the named matrices
took a scan of every entry per name (quadratic).
"""

from __future__ import annotations

import json
import os
import pathlib
import random
import subprocess
import sys
import resource
import tempfile

TREE = pathlib.Path(__file__).resolve().parent.parent
TIMEOUT = 200.0


def documents(folder: pathlib.Path) -> dict[str, pathlib.Path]:
    random.seed(1)
    shapes = {
        "300,000 decimals": {"x": [random.random() for _ in range(300_000)]},
        "125,000 named 2x2 matrices": {"x": [{"name": f"n{i}", "matrix": [[1, 2], [3, 4]]} for i in range(125_000)]},
        "4,000 x 100 expressions": {"x": [[f"q{i}*sin(q{i})" for i in range(100)] for _ in range(4000)]},
    }
    paths = {}
    for k, (label, body) in enumerate(shapes.items()):
        path = folder / f"doc{k}.json"
        path.write_text(json.dumps({"robotspec": 1, "command": "fk", **body}))
        paths[label] = (path, path)
    changed = shapes["125,000 named 2x2 matrices"]["x"]
    changed[-1] = {"name": changed[-1]["name"], "matrix": [[1, 2], [3, 5]]}
    path = folder / "doc1-changed.json"
    path.write_text(json.dumps({"robotspec": 1, "command": "fk", "x": changed}))
    paths["the same, one entry changed"] = (paths["125,000 named 2x2 matrices"][0], path)
    return paths


def seconds(tree: pathlib.Path, old: pathlib.Path, new: pathlib.Path) -> str:
    """CPU seconds (user + system) of the child, best of 2: the figure a loaded machine does not inflate."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    best = None
    for _ in range(2):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        try:
            done = subprocess.run([sys.executable, "-m", "robotspec", "diff", str(old), str(new)], env=env,
                                  cwd=old.parent, capture_output=True, timeout=TIMEOUT, check=False)  # not this
            # tree's folder: python -m puts the working directory first on sys.path
        except subprocess.TimeoutExpired:
            return f"> {TIMEOUT:.0f} s wall"
        expected = (0, b")") if old == new else (1, b"n124999[1,1]")  # 'same; unchanged: N (...)', the change
        if done.returncode != expected[0] or expected[1] not in done.stdout:
            return f"exit {done.returncode}"
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        elapsed = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
        best = elapsed if best is None else min(best, elapsed)
    return f"{best:.2f} s"


def main() -> None:
    baseline = pathlib.Path(sys.argv[1]).resolve() if len(sys.argv) > 1 else None
    with tempfile.TemporaryDirectory() as folder:
        paths = documents(pathlib.Path(folder))
        print(f"{'document':32} {'MB':>5} {'this tree':>10}" + (f" {'baseline':>10}" if baseline else ""))
        for label, (old, new) in paths.items():
            row = f"{label:32} {new.stat().st_size / 1e6:5.1f} {seconds(TREE, old, new):>10}"
            if baseline:
                row += f" {seconds(baseline, old, new):>10}"
            print(row, flush=True)


if __name__ == "__main__":
    main()
