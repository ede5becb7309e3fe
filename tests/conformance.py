"""The conformance matrix (issue 18): every command on every robot class and URDF, run through a
real subprocess, each cell ok, a documented refusal (exit 2, a located message), never a traceback
and never unbounded.

One driver subprocess per robot runs its commands through ``robotspec.cli.main`` in turn (the
imports are paid once, as in tests/test_hostile.py) and reports, per command, the exit status,
the CPU time it took, stdout (JSON where asked) and stderr. tests/test_conformance.py (classes) and
tests/test_conformance_urdf.py (URDFs) run a cheap slice and check the numbers against Pinocchio and the typed oracles; bench/conformance.py runs
the whole matrix and prints it (robots x commands: ok / refused / time).
"""

from __future__ import annotations

import json
import os
import pathlib
import re
import subprocess
import sys
import sysconfig

ROOT = pathlib.Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"


def example_robot_data() -> pathlib.Path | None:
    """example-robot-data's robots directory (its wheel installs only data, under cmeel.prefix), or None."""
    for base in {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}:
        robots = pathlib.Path(base) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if robots.is_dir():
            return robots
    return None


def urdf_files() -> list[pathlib.Path]:
    """Every URDF example-robot-data ships, sorted."""
    robots = example_robot_data()
    return sorted(robots.rglob("*.urdf")) if robots else []


def urdf_name(path: pathlib.Path) -> str:
    """A short unique name: the file's stem, with its package where two files share a stem (anymal)."""
    stems = [p.stem for p in urdf_files()]
    if stems.count(path.stem) < 2:
        return path.stem
    return f"{path.relative_to(example_robot_data()).parts[0].removesuffix('_description')}/{path.stem}"


# Small specs typed here for the classes no shipped file covers alone.
GENERAL_SYMBOLIC = """\
# general joints whose origins hold parameters without values (l1) and with them (l2)
robotspec: 1
name: general-symbolic
parameters: {l1: null, l2: 0.25, m: null}
links:
  - {name: a, joint: revolute, origin: {xyz: [0, 0, 0.1]}, axis: [0, 0, 1], mass: m, com: [0.1, 0, 0],
     inertia: {ixx: 0.01, iyy: 0.02, izz: 0.02}}
  - {name: b, joint: revolute, origin: {xyz: [l1, 0, 0], rpy: [0.2, 0, 0]}, axis: [0, 1, 1], mass: 1,
     com: [0.1, 0, 0], inertia: {ixx: 0.01, iyy: 0.01, izz: 0.01}}
  - {name: c, joint: prismatic, origin: {xyz: [l2, 0, 0]}, axis: [1, 0, 0], mass: 0.5,
     com: [0, 0, 0], inertia: {ixx: 0.001, iyy: 0.001, izz: 0.001}}
"""

MODIFIED_DH = """\
# modified DH (Craig), three revolute joints, a tool and a base turned about z
robotspec: 1
name: modified-3r
convention: modified
base: {xyz: [0, 0, 0.2], rpy: [0, 0, 0.3]}
tool: {xyz: [0, 0, 0.1]}
links:
  - {joint: revolute, theta: q1, a: 0, alpha: 0, d: 0.3, mass: 2, com: [0, 0, -0.1],
     inertia: {ixx: 0.02, iyy: 0.02, izz: 0.01}, limits: [-2.5, 2.5]}
  - {joint: revolute, theta: q2, a: 0.1, alpha: -pi/2, d: 0, mass: 1.5, com: [0.2, 0, 0],
     inertia: {ixx: 0.01, iyy: 0.03, izz: 0.03}, limits: [-2, 2]}
  - {joint: revolute, theta: q3, a: 0.4, alpha: 0, d: 0.05, mass: 1, com: [0.15, 0, 0],
     inertia: {ixx: 0.005, iyy: 0.02, izz: 0.02}, limits: [-2.5, 2.5]}
"""

MIMIC_URDF = """\
<?xml version="1.0"?>
<robot name="mimic-arm">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0.2 0 0"/><mass value="1.5"/>
    <inertia ixx="0.01" iyy="0.05" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="lower"><inertial><origin xyz="0.15 0 0"/><mass value="0.8"/>
    <inertia ixx="0.005" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tip"><inertial><origin xyz="0.05 0 0"/><mass value="0.2"/>
    <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.3" rpy="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="2"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="lower"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="2"/>
    <mimic joint="shoulder" multiplier="-0.5" offset="0.1"/></joint>
  <joint name="wrist" type="revolute"><parent link="lower"/><child link="tip"/>
    <origin xyz="0.3 0 0" rpy="0 0 0.4"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="2"/></joint>
</robot>
"""


def robot_classes(tmp: pathlib.Path, light: bool = False) -> dict[str, pathlib.Path]:
    """{class: spec path}: every robot class of issue 18, shipped or typed (written into ``tmp``);
    ``light`` takes a typed 3R for modified DH instead of the 7-axis Panda (the test suite's slice)."""
    (tmp / "general-symbolic.yaml").write_text(GENERAL_SYMBOLIC)
    (tmp / "mimic-arm.urdf").write_text(MIMIC_URDF)
    (tmp / "modified-3r.yaml").write_text(MODIFIED_DH)
    return {
        "standard DH (symbolic)": ROOT / "specs" / "planar-2r.yaml",
        "standard DH, motors": ROOT / "specs" / "puma560.yaml",
        "modified DH": tmp / "modified-3r.yaml" if light else ROOT / "specs" / "panda.yaml",
        "prismatic": ROOT / "specs" / "cartesian-ppp.yaml",
        "general joints, symbolic": tmp / "general-symbolic.yaml",
        "general joints, tool, rotated base": DATA / "general-arm.yaml",
        "tree": DATA / "general-tree.yaml",
        "coupled coordinates": DATA / "coupled.yaml",
        "moving origins": DATA / "moving-origin.yaml",
        "mimic joint (URDF)": tmp / "mimic-arm.urdf",
        "closed chain (five-bar)": ROOT / "specs" / "five-bar.yaml",
    }


def configuration(n: int, seed: int = 0) -> str:
    """n values in (-0.9, 0.9), reproducible: a generic configuration for --at, --qd, --qdd."""
    import numpy as np
    return ",".join(f"{x:.6f}" for x in np.random.default_rng(seed).uniform(-0.9, 0.9, n))


CODEGEN_BUDGET = 60.0
"""The least --budget of the codegen, fk and jacobian cells (the CLI's default): a lower plan budget applies
to the others."""


def commands(spec: pathlib.Path, n: int, tmp: pathlib.Path, budget: float, full: bool,
             codegen_budget: float = CODEGEN_BUDGET) -> dict[str, list[str]]:
    """{cell name: arguments} for one robot; ``full`` adds the costly symbolic and identification cells.
    The codegen, fk and jacobian cells get at least ``codegen_budget`` (bench/conformance.py lowers it
    for the full matrix, where the symbolic cells of large trees would each use all of it)."""
    at, qd, qdd = (configuration(n, seed) for seed in (1, 2, 3))
    out = tmp / re.sub(r"\W", "_", spec.stem)
    cheap = {
        "validate": ["validate"],
        "info": ["info", "-f", "json"],
        "fk --at": ["fk", "--at", at, "-f", "json"],
        "jacobian --at": ["jacobian", "--at", at, "-f", "json"],
        "dynamics --at": ["dynamics", "--at", at, "--qd", qd, "--qdd", qdd, "-f", "json", "--budget", f"{budget:g}"],
    }
    if not full:
        return cheap
    budgeted = ["--budget", f"{budget:g}"]
    # codegen derives everything a spec has (a class's whole dynamics), and the symbolic fk and jacobian
    # of the classes take 1-3 s of CPU on a busy machine: at least the CLI's default budget, so that the
    # slice's 2 s stops the symbolic questions it means to stop, not the answers it checks (the budget of
    # fk and jacobian is tested on its own: test_symbolic_jacobian_of_a_large_tree_stops_at_its_budget)
    coded = ["--budget", f"{max(budget, codegen_budget):g}"]
    urdf = spec.suffix == ".urdf"
    cells = {
        **cheap,
        "fk": ["fk", "-f", "json", *coded],
        "jacobian": ["jacobian", "-f", "json", *coded],
        "singular": ["singular", "-f", "json", *budgeted],
        "dynamics": ["dynamics", "-f", "json", *budgeted],
        "ik --target-of": ["ik", "--target-of", at, "-f", "json"],
        "sweep": ["sweep", "--samples", "3", "-q", "-o", f"{out}.rrd"],
        "codegen numpy": ["codegen", "--lang", "numpy", "-o", f"{out}_numpy.py",
                          *coded],   # all of fk, J, M, C, g, tau
        "codegen c --what fk,g": ["codegen", "--lang", "c", "--what", "fk,g", "-o", f"{out}.c", *coded],
        "codegen python --what jacobian,M": ["codegen", "--lang", "python", "--what", "jacobian,M",
                                             "-o", f"{out}_python.py", *coded],
        "codegen --what Y,Yb": ["codegen", "--what", "Y,Yb", "-o", f"{out}_y.py", *coded],
        "codegen --what ik": ["codegen", "--what", "ik", "-o", f"{out}_ik.py", *coded],
        "regressor": ["regressor", "--numeric", "-f", "json"],
        "excite": ["excite", "--simulate", "--samples", "40", "--iterations", "5", "--harmonics", "2",
                   "-o", f"{out}_excite.csv", "--summary", f"{out}_excite.txt"],
        "identify": ["identify", f"{out}_excite.csv", "-f", "json"],
        "convert": ["convert", "-o", f"{out}_converted{'.yaml' if urdf else '.urdf'}"],
        "convert back": ["convert", f"{out}_converted{'.yaml' if urdf else '.urdf'}",
                         "-o", f"{out}_back{'.urdf' if urdf else '.yaml'}"],
        "derive": ["derive", "-o", f"{out}_derived", *budgeted],
        "check": ["check", "--against", f"{out}_derived", *budgeted],
    }
    return cells


DRIVER = r"""
import contextlib, io, json, resource, sys, time, traceback
from robotspec.cli import main

def cpu():
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime

for spec, plan in json.load(open(sys.argv[1])):
    for name, arguments in plan.items():
        command = [arguments[0], *([] if name == "convert back" else [spec]), *arguments[1:]]
        out, err = io.StringIO(), io.StringIO()
        status, start, wall = 0, cpu(), time.monotonic()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                main(command)
            except SystemExit as exc:
                status = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
            except BaseException:
                status = "crash"
                err.write(traceback.format_exc())
        print(json.dumps({"spec": spec, "cell": name, "command": command, "status": status, "cpu": cpu() - start,
                          "wall": time.monotonic() - wall, "stdout": out.getvalue()[:20000000],
                          "stderr": err.getvalue()[-20000:]}), flush=True)
"""


def coordinates_of(spec: pathlib.Path) -> int:
    """The number of coordinates robotspec reads in ``spec`` (0 when it does not load)."""
    from robotspec.spec.errors import RobotspecError
    from robotspec.spec.loader import load_spec
    try:
        return load_spec(str(spec)).n
    except RobotspecError:
        return 0


def run_plans(plans: list[tuple[pathlib.Path, dict]], tmp: pathlib.Path, timeout: float) -> dict:
    """{spec: {cell: result}} from one driver subprocess running every (spec, plan) in turn; the
    cell the driver was in when ``timeout`` (wall seconds, all of them) ran out is reported with
    status 'timeout', and the cells after it are missing."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""),
               ROBOTSPEC_PROGRESS="0")
    job = tmp / f"plan-{os.getpid()}-{len(list(tmp.glob('plan-*')))}.json"
    job.write_text(json.dumps([[str(spec), plan] for spec, plan in plans]))
    log = job.with_suffix(".jsonl")
    with open(log, "w") as handle:
        process = subprocess.Popen([sys.executable, "-c", DRIVER, str(job)], cwd=tmp, env=env,
                                   stdout=handle, stderr=subprocess.DEVNULL)
        try:
            process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    results: dict = {str(spec): {} for spec, _ in plans}
    for line in log.read_text().splitlines():
        if line.startswith("{"):
            record = json.loads(line)
            results[record["spec"]][record["cell"]] = record
    for spec, plan in plans:
        missing = [name for name in plan if name not in results[str(spec)]]
        if missing:
            status = "timeout" if process.returncode in (-9, None) else f"driver exit {process.returncode}"
            results[str(spec)][missing[0]] = {"spec": str(spec), "cell": missing[0], "command": plan[missing[0]],
                                              "status": status, "cpu": None, "wall": None, "stdout": "", "stderr": ""}
            break  # the cells after the one that did not finish were not run
    return results


def run_robot(spec: pathlib.Path, plan: dict[str, list[str]], tmp: pathlib.Path, timeout: float) -> dict:
    """{cell: result} of one robot's plan (:func:`run_plans`)."""
    return run_plans([(spec, plan)], tmp, timeout)[str(spec)]


LOCATED = re.compile(r"^(robotspec: error: .+|.+:\d+:\d+: .+)$")


def verdict(result: dict, spec: pathlib.Path) -> tuple[str, str]:
    """('ok' | 'refused' | 'RED', why): exit 0; exit 2 with every stderr line a located message or a
    'robotspec: error:' (warnings, stage lines beside it); anything else is red."""
    status, stderr = result["status"], result["stderr"]
    if "Traceback" in stderr:
        return "RED", "traceback: " + stderr.strip().splitlines()[-1][:300]
    if status == 0:
        return "ok", ""
    if status == 2:
        lines = [line for line in stderr.strip().splitlines() if line and "warning:" not in line
                 and not line.startswith("robotspec: ") or line.startswith("robotspec: error:")]
        bad = [line for line in lines if not LOCATED.match(line)]
        if lines and not bad:
            return "refused", lines[-1][:400]
        return "RED", f"exit 2 without a located message: {(bad or ['(none)'])[0][:300]}"
    if status == 1 and result["cell"] == "check":
        return "RED", "check found the fresh derivation stale"
    return "RED", f"status {status}: {stderr.strip()[-300:]}"
