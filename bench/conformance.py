"""The conformance matrix of issue 18 in full: every robot class and every example-robot-data URDF
x every command (tests/conformance.py), for this tree beside a baseline checkout, same run.

    git worktree add --detach /tmp/base REV      # the baseline: any earlier revision
    python bench/conformance.py [/tmp/base] [--budget SECONDS] [--only "NAME;NAME"]

Each cell is 'ok', 'refused' (exit 2 with a located message) or RED (a traceback, another exit
status, an unlocated message, or no answer within the robot's time limit), with the CPU seconds
it took. The baseline tree runs the same plan with its own package (PYTHONPATH) and this
interpreter; a cell it does not know (an option it lacks) shows as refused by typer there.
The last lines count the cells of each kind per tree.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "tests"))
import conformance  # noqa: E402

ROBOT_TIMEOUT = 1800.0  # wall seconds for all the commands of one robot


def robots(tmp: pathlib.Path, only: set[str]) -> dict[str, pathlib.Path]:
    found = dict(conformance.robot_classes(tmp))
    found.update({conformance.urdf_name(p): p for p in conformance.urdf_files()})
    return {k: v for k, v in found.items() if not only or k in only}


def run_tree(tree: pathlib.Path, table: dict, tmp: pathlib.Path, budget: float) -> dict:
    os.environ["PYTHONPATH"] = str(tree)
    conformance.ROOT = tree
    result = {}
    for name, spec in table.items():
        n = conformance.coordinates_of(spec) or 1
        plan = conformance.commands(spec, n, tmp, budget, full=True)
        start = time.monotonic()
        cells = conformance.run_robot(spec, plan, tmp, ROBOT_TIMEOUT)
        result[name] = {cell: (conformance.verdict(r, spec), r["cpu"]) for cell, r in cells.items()}
        reds = [cell for cell, ((kind, _), _) in result[name].items() if kind == "RED"]
        print(f"# {tree.name}: {name}: {time.monotonic() - start:.0f} s wall, red: {', '.join(reds) or 'none'}",
              file=sys.stderr, flush=True)
    return result


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("baseline", nargs="?")
    parser.add_argument("--budget", type=float, default=60.0)
    parser.add_argument("--only", default="", help="robots to run, separated by ;")
    args = parser.parse_args()
    only = {x for x in args.only.split(";") if x}
    trees = [pathlib.Path(__file__).resolve().parent.parent]
    if args.baseline:
        trees.append(pathlib.Path(args.baseline).resolve())
    import platform
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, {platform.python_implementation()} "
          f"{platform.python_version()}, load average {os.getloadavg()[0]:.1f} at the start")
    with tempfile.TemporaryDirectory() as directory:
        tmp = pathlib.Path(directory)
        table = robots(tmp, only)
        results = {tree: run_tree(tree, table, tmp, args.budget) for tree in trees}
    cells = list(conformance.commands(pathlib.Path("x.yaml"), 1, pathlib.Path("."), args.budget, True))
    for tree, result in results.items():
        print(f"\n## {tree.name}: robots x commands (ok / refused / RED, CPU seconds)")
        print("| robot | " + " | ".join(cells) + " |")
        print("|---" * (len(cells) + 1) + "|")
        totals: dict = {}
        for name, row in result.items():
            entries = []
            for cell in cells:
                if cell not in row:
                    entries.append("-")
                    continue
                (kind, why), cpu = row[cell]
                totals[kind] = totals.get(kind, 0) + 1
                entries.append(f"{kind} {cpu:.1f}" if cpu is not None else kind)
            print(f"| {name} | " + " | ".join(entries) + " |")
        print(f"\n{tree.name}: " + ", ".join(f"{totals.get(k, 0)} {k}" for k in ("ok", "refused", "RED")))
        for name, row in result.items():
            for cell, ((kind, why), _) in row.items():
                if kind != "ok":
                    print(f"  {name} / {cell}: {kind}: {why}")


if __name__ == "__main__":
    main()
