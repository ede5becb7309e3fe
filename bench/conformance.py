"""The conformance matrix of issue 18 in full: every robot class and every example-robot-data URDF
x every command (tests/conformance.py), for this tree beside a baseline checkout, same run.

    git worktree add --detach /tmp/base REV      # the baseline: any earlier revision
    python bench/conformance.py [/tmp/base] [--budget SECONDS] [--codegen-budget SECONDS]
        [--only "NAME;NAME"] [--rows DIR] [--shard I/K] [--robot-timeout SECONDS] [--table FILE]
    python bench/conformance.py --report DIR [--table FILE]     # the table of the rows in DIR, no run

Each cell is 'ok', 'refused' (exit 2 with a located message) or RED (a traceback, another exit
status, an unlocated message, or no answer within the robot's time limit), with the CPU seconds
it took. The baseline tree runs the same plan with its own package (PYTHONPATH) and this
interpreter; a cell it does not know (an option it lacks) shows as refused by typer there.
The last lines count the cells of each kind per tree.

``--budget`` goes to fk, jacobian, singular, dynamics, derive and check; ``--codegen-budget``
(default the CLI's 60 s) is the least budget of the codegen, fk and jacobian cells. With
``--rows DIR`` each robot's row is written to DIR/TREE/ROBOT.json as soon as the robot is done,
and a robot whose row is there already is not run again: an interrupted run resumes where it
stopped, and ``--shard I/K`` (robots I, I+K, I+2K, ... of the sorted list) splits one run across
processes that share DIR (a robot being run is claimed in DIR/TREE/ROBOT.claim, so that
processes taking the list from both ends, ``--reverse``, meet in the middle without running one
robot twice). ``--table FILE`` also writes the markdown table and the refusals there.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import re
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


def row_file(rows: pathlib.Path, tree: pathlib.Path, name: str) -> pathlib.Path:
    return rows / tree.name / (re.sub(r"[^\w.-]+", "_", name) + ".json")


def claim(saved: pathlib.Path) -> bool:
    """Whether this process may run the robot whose row is ``saved``: no other live process of the
    run has claimed it (SAVED.claim holds the claimant's process id)."""
    marker = saved.with_suffix(".claim")
    saved.parent.mkdir(parents=True, exist_ok=True)
    try:
        holder = int(marker.read_text())
        os.kill(holder, 0)
        return holder == os.getpid()
    except (FileNotFoundError, ValueError, ProcessLookupError):
        marker.write_text(str(os.getpid()))
        return True


def run_tree(tree: pathlib.Path, table: dict, tmp: pathlib.Path, args) -> dict:
    """{robot: {cell: {kind, why, cpu, wall, status}}} of ``tree``, read from ``args.rows`` where a
    robot's row is there already, run (and written there) otherwise."""
    os.environ["PYTHONPATH"] = str(tree)
    conformance.ROOT = tree
    result = {}
    for name, spec in table.items():
        saved = row_file(args.rows, tree, name) if args.rows else None
        if saved and saved.exists():
            result[name] = json.loads(saved.read_text())["cells"]
            continue
        if saved and not claim(saved):
            continue  # another process of this run has it
        n = conformance.coordinates_of(spec) or 1
        plan = conformance.commands(spec, n, tmp, args.budget, full=True, codegen_budget=args.codegen_budget)
        start = time.monotonic()
        cells = conformance.run_robot(spec, plan, tmp, args.robot_timeout)
        row = {}
        for cell, record in cells.items():
            kind, why = conformance.verdict(record, spec)
            row[cell] = {"kind": kind, "why": why, "cpu": record["cpu"], "wall": record["wall"],
                         "status": record["status"]}
            if kind == "RED":
                row[cell]["stderr"] = record["stderr"][-4000:]
        result[name] = row
        wall = time.monotonic() - start
        if saved:
            saved.parent.mkdir(parents=True, exist_ok=True)
            saved.write_text(json.dumps({"robot": name, "spec": str(spec), "wall": wall, "budget": args.budget,
                                         "codegen_budget": args.codegen_budget,
                                         "load": os.getloadavg()[0], "date": time.strftime("%Y-%m-%d %H:%M"),
                                         "cells": row}, indent=1))
        reds = [cell for cell, entry in row.items() if entry["kind"] == "RED"]
        print(f"# {tree.name}: {name}: {wall:.0f} s wall, red: {', '.join(reds) or 'none'}",
              file=sys.stderr, flush=True)
    return result


# Every class of refusal the matrix meets, once: (a fragment of its message, why it is the right answer).
# A refusal matching none is listed as unclassified, to be classified here or fixed.
REFUSAL_CLASSES = [
    ("stopped at its budget of", "a symbolic derivation (fk, jacobian, singular, dynamics, codegen, derive, check) ran "
     "past --budget CPU seconds; the message names the stage and the numeric command that answers (--at, --numeric)"),
    ("no closed form found", "codegen --what ik: no closed-form inverse kinematics (the tip's chain is not a serial "
     "chain of all the coordinates, more joints than task directions, or entries not polynomial in sines and cosines); "
     "`ik` answers numerically"),
    ("not a polynomial in the sines and cosines", "singular/derive/check need the Jacobian polynomial in sin q, cos q: "
     "half angles (a mimic multiplier of -0.5, q/2 in a moving origin) are not (docs/output.md, singular)"),
    ("data rows for", "identify of the plan's 40 excitation rows: fewer rows than base parameters, so the fit is "
     "underdetermined (a longer excitation answers)"),
    ("a URDF holds numbers only", "convert to URDF of a spec with parameters without a value (--set NAME=VALUE)"),
    ("value (--set NAME=VALUE)", "a numeric command (ik, sweep, regressor, excite, identify, codegen --what ik) on a spec "
     "with parameters without a value"),
    ("samples need a range", "sweep --samples of a prismatic coordinate with no limits in the spec"),
    ("a URDF joint moves about or along its one axis", "convert to URDF of a link whose alpha or axis moves with a "
     "coordinate (trees of general joints, coupled coordinates): URDF joints have one fixed axis"),
    ("a URDF joint's origin is fixed", "convert to URDF of a moving origin (an origin that moves with coordinates)"),
    ("cannot read", "convert back / identify of the file the refused cell before it (convert, excite) did not write"),
    ("which is not a joint", "a URDF whose mimic joint names a joint it does not have (alex_psyonic_hands); "
     "--ignore-mimic reads it"),
    ("has no moving joint", "a URDF with no revolute, continuous or prismatic joint (a free-flying base only)"),
    ("has no <link>", "a URDF <robot> without links (ur3.urdf of example-robot-data holds only a macro call)"),
]


def refusal_class(why: str) -> str | None:
    return next((fragment for fragment, _ in REFUSAL_CLASSES if fragment in why), None)


def report(results: dict[str, dict], cells: list[str], budgets: dict | None = None) -> str:
    """The markdown of each tree's robots x commands table (each robot with its number of
    coordinates and, where ``budgets`` has it, the --budget / --codegen-budget of its row), the counts of each kind per cell, the refusals by class and the red cells."""
    with tempfile.TemporaryDirectory() as directory:
        sizes = {name: conformance.coordinates_of(path) for name, path in robots(pathlib.Path(directory), set()).items()}
    lines = []
    for tree, result in results.items():
        lines += [f"\n## {tree}: robots x commands (ok / refused / RED, CPU seconds)\n",
                  "| robot (coordinates, budgets) | " + " | ".join(cells) + " | CPU s |", "|---" * (len(cells) + 2) + "|"]
        totals: dict = {}
        for name, row in result.items():
            entries = []
            for cell in cells:
                if cell not in row:
                    entries.append("-")
                    continue
                entry = row[cell]
                totals[entry["kind"]] = totals.get(entry["kind"], 0) + 1
                entries.append(f"{entry['kind']} {entry['cpu']:.1f}" if entry["cpu"] is not None else entry["kind"])
            cpu = sum(entry["cpu"] or 0.0 for entry in row.values())
            budget = " " + "/".join(f"{b:g} s" for b in budgets[name]) if budgets and name in budgets else ""
            lines.append(f"| {name} ({sizes.get(name, '?')}){budget} | " + " | ".join(entries) + f" | {cpu:.0f} |")
        lines.append(f"\n{tree}: {len(result)} robots, "
                     + ", ".join(f"{totals.get(k, 0)} {k}" for k in ("ok", "refused", "RED")) + "\n")
        kinds = {}
        for name, row in result.items():
            for cell, entry in row.items():
                kinds.setdefault(entry["kind"], {}).setdefault(cell, 0)
                kinds[entry["kind"]][cell] += 1
        for kind, per_cell in kinds.items():
            lines.append(f"- {kind}: " + ", ".join(f"{cell} {count}" for cell, count in per_cell.items()))
        lines.append(f"\n### {tree}: the refusals, one line per class\n")
        classes: dict = {}
        for name, row in result.items():
            for cell, entry in row.items():
                if entry["kind"] == "refused":
                    classes.setdefault(refusal_class(entry["why"]), []).append((name, cell, entry["why"]))
        for fragment, reason in REFUSAL_CLASSES + [(None, "unclassified")]:
            if fragment in classes:
                found = classes[fragment]
                cells = sorted({cell for _, cell, _ in found})
                lines.append(f"- **{fragment or 'unclassified'}** ({len(found)} cells: {', '.join(cells)}): {reason}. "
                             f"For example {found[0][0]} / {found[0][1]}: `{found[0][2][:300]}`")
        reds = [(name, cell, entry) for name, row in result.items() for cell, entry in row.items()
                if entry["kind"] == "RED"]
        if reds:
            lines.append(f"\n### {tree}: the red cells\n")
            lines += [f"- {name} / {cell}: {entry['why']}" for name, cell, entry in reds]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("baseline", nargs="?")
    parser.add_argument("--budget", type=float, default=60.0)
    parser.add_argument("--codegen-budget", type=float, default=conformance.CODEGEN_BUDGET)
    parser.add_argument("--only", default="", help="robots to run, separated by ;")
    parser.add_argument("--rows", type=pathlib.Path, help="a directory keeping each robot's row (resumes)")
    parser.add_argument("--shard", default="0/1", help="I/K: run robots I, I+K, ... only")
    parser.add_argument("--reverse", action="store_true", help="take the robots from the end of the list")
    parser.add_argument("--robot-timeout", type=float, default=ROBOT_TIMEOUT)
    parser.add_argument("--report", type=pathlib.Path, help="print the table of the rows in this directory")
    parser.add_argument("--table", type=pathlib.Path, help="also write the table to this file")
    args = parser.parse_args()
    cells = list(conformance.commands(pathlib.Path("x.yaml"), 1, pathlib.Path("."), args.budget, True))
    budgets: dict = {}
    summary: list[str] = []
    if args.report:
        with tempfile.TemporaryDirectory() as directory:
            order = list(robots(pathlib.Path(directory), set()))
        results = {}
        for tree in sorted(args.report.iterdir()):
            rows = [json.loads(p.read_text()) for p in tree.glob("*.json")]
            rows.sort(key=lambda row: order.index(row["robot"]) if row["robot"] in order else len(order))
            results[tree.name] = {row["robot"]: row["cells"] for row in rows}
            if rows:
                loads = [row["load"] for row in rows]
                dates = sorted(row["date"] for row in rows)
                summary.append(f"{tree.name}: {len(rows)} rows written {dates[0]} to {dates[-1]}, load average "
                      f"{min(loads):.1f}-{max(loads):.1f} as each robot ended, {sum(row['wall'] for row in rows):.0f} "
                      f"s of wall in all.")
            budgets.update({row["robot"]: (row["budget"], row["codegen_budget"]) for row in rows if "budget" in row})
    else:
        only = {x for x in args.only.split(";") if x}
        index, count = (int(x) for x in args.shard.split("/"))
        trees = [pathlib.Path(__file__).resolve().parent.parent]
        if args.baseline:
            trees.append(pathlib.Path(args.baseline).resolve())
        import platform
        print(f"machine: {platform.machine()}, {os.cpu_count()} cores, {platform.python_implementation()} "
              f"{platform.python_version()}, load average {os.getloadavg()[0]:.1f} at the start")
        with tempfile.TemporaryDirectory() as directory:
            tmp = pathlib.Path(directory)
            table = dict(list(robots(tmp, only).items())[index::count][::-1 if args.reverse else 1])
            results = {tree.name: run_tree(tree, table, tmp, args) for tree in trees}
    text = report(results, cells, budgets)
    if args.report:
        import platform
        text = (f"# The conformance matrix (bench/conformance.py --report)\n\nRows of {args.report} (machine: {platform.machine()}, {os.cpu_count()} cores, "
                f"{platform.python_implementation()} {platform.python_version()}). " + " ".join(summary) + "\n" + text)
    print(text)
    if args.table:
        args.table.write_text(text)


if __name__ == "__main__":
    main()
