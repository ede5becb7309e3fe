"""URDF input: command times and generated-code operation counts, beside baselines from the same run.

    python bench/bench_urdf.py

- command wall times (start-up included), best of three: converting the 7-axis
  Panda URDF (to DH rows and to general joints) and the UR5 URDF, singular and
  dynamics of the UR5 URDF, beside `robotspec validate` of the shipped YAML Panda
  (the start-up baseline) and singular/dynamics of the typed DH UR5;
- codegen operation counts (baked parameters) of the UR5 read from its URDF, as
  general joints (the URDF as it is) and through convert --dh standard, beside the
  hand-typed DH spec specs/ur5.yaml. The URDF's inertial numbers are its own (diagonal
  inertias, centres of mass on the link axes), so M, g and tau differ in size too.
"""

from __future__ import annotations

import pathlib
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF = ROOT / "tests" / "data" / "urdf"
ROBOTSPEC = [sys.executable, "-m", "robotspec"]


def wall(args) -> float:
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        subprocess.run(ROBOTSPEC + [str(a) for a in args], check=True, capture_output=True)
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    print("| command | wall s (best of 3) |")
    print("|---|---|")
    for args in (["validate", ROOT / "specs" / "panda.yaml"],
                 ["convert", URDF / "panda.urdf", "--dh", "modified", "--tip", "panda_hand_tcp"],
                 ["convert", URDF / "panda.urdf"],
                 ["convert", URDF / "ur5.urdf", "--dh", "standard"],
                 ["singular", ROOT / "specs" / "ur5.yaml"], ["singular", URDF / "ur5.urdf"],
                 ["dynamics", ROOT / "specs" / "ur5.yaml"], ["dynamics", URDF / "ur5.urdf"]):
        print(f"| robotspec {' '.join(a if isinstance(a, str) else a.name for a in args)} | {wall(args):.2f} |")

    from robotspec.codegen.generate import code_model
    from robotspec.convert.dh import dh_document
    from robotspec.spec.loader import load_spec, loads_spec
    from robotspec.spec.urdf import read_urdf_file
    from_urdf = loads_spec(dh_document(read_urdf_file(URDF / "ur5.urdf"), "standard").text, "ur5.urdf")
    typed = load_spec(ROOT / "specs" / "ur5.yaml")
    print()
    print("| UR5 operations (baked) | fk | jacobian | M | C | g | tau |")
    print("|---|---|---|---|---|---|---|")
    for label, spec in (("specs/ur5.yaml (typed DH)", typed), ("ur5.urdf via convert --dh standard", from_urdf),
                        ("ur5.urdf as general joints", load_spec(URDF / "ur5.urdf"))):
        stats = code_model(spec, ("fk", "jacobian")).stats()
        stats.update(code_model(spec, ("M", "C", "g", "tau")).stats())
        print(f"| {label} | " + " | ".join(str(stats[name]["total"]) for name in ("fk", "jacobian", "M", "C", "g", "tau"))
              + " |")

if __name__ == "__main__":
    main()
