"""A closed chain read back from URDF + sidecar (robotspec.spec.urdf_loops).

Round trip: specs/loops/*.yaml -> convert -> NAME.urdf + NAME.loops.yaml -> read (the sidecar picked up
beside the URDF) -> convert -> YAML -> convert -> URDF + sidecar -> read. The round-tripped chain must be the
original: at the original's named configurations (coordinates matched by name) its loops close and its end
effector is where the original's is, fk finds the same assembly modes, and the closed chain's dynamics
(D_a, c_a, g_a, tau_a and the loop forces) at an assembled state are the original's. The original's
numbers come from its own spec file; the URDF writer and reader are the code under test.

The sidecar is untrusted input: bad content is a located error (FILE:LINE:COL in the sidecar, exit 2, no
traceback), through a real subprocess.
"""

from __future__ import annotations

import numpy as np
import pytest

from conftest import ROOT
from test_loops_spec import run_all
from robotspec.convert.loops_sidecar import loops_sidecar, sidecar_path
from robotspec.convert.urdf_writer import write_urdf
from robotspec.loops.check import check_loops
from robotspec.loops.dynamics import closed_dynamics
from robotspec.loops.kinematics import closed_fk
from robotspec.spec.errors import SpecError
from robotspec.spec.loader import load_spec, spec_text

LOOPS = ROOT / "specs" / "loops"


def to_urdf(spec, path) -> None:
    """Write ``spec`` as path (.urdf) and its sidecar beside it, as convert does."""
    path.write_text(write_urdf(spec), encoding="utf-8")
    path.with_name(path.stem + ".loops.yaml").write_text(loops_sidecar(spec, path.name), encoding="utf-8")


def round_trip(name, tmp_path):
    original = load_spec(LOOPS / name)
    first = tmp_path / "first.urdf"
    to_urdf(original, first)
    from_urdf = load_spec(first)
    yaml_path = tmp_path / "back.yaml"
    yaml_path.write_text(spec_text(from_urdf), encoding="utf-8")     # what convert first.urdf -o back.yaml writes
    second = tmp_path / "second.urdf"
    to_urdf(load_spec(yaml_path), second)
    return original, load_spec(second)


def permutation(original, other) -> list[int]:
    """other's coordinate k is original's permutation[k] (by name)."""
    names = [q.name for q in original.coordinates]
    return [names.index(q.name) for q in other.coordinates]


@pytest.fixture(scope="module")
def five_bar(tmp_path_factory):
    original, back = round_trip("five-bar.yaml", tmp_path_factory.mktemp("sidecar"))
    return check_loops(original, with_gamma=True), check_loops(back, with_gamma=True)


def test_round_trip_keeps_the_loops(five_bar):
    original, back = (s.spec for s in five_bar)
    assert [j.name for j in back.loops.joints] == ["elbow"] and back.loops.joints[0].joint == "revolute"
    assert [q.name for q in back.loops.actuated] == [q.name for q in original.loops.actuated]
    assert set(back.configurations) == set(original.configurations) == {"home", "square"}
    assert back.path.endswith("second.urdf") and any("loops: 1 loop joint from second.loops.yaml" in note
                                                     for note in back.conversion)


def test_round_trip_fk_and_dynamics_are_the_originals(five_bar):
    original, back = five_bar
    order = permutation(original.spec, back.spec)
    for name, q in original.spec.configurations.items():
        q = np.array([float(x) for x in q])
        assert np.max(np.abs(back.kernel.residual(q[order]))) <= 1e-12
        assert np.allclose(back.kernel.end_effector(q[order])[0], original.kernel.end_effector(q)[0], atol=1e-12)
    mine, theirs = closed_fk(back, [0.3, 1.9]).modes, closed_fk(original, [0.3, 1.9]).modes
    assert len(mine) == len(theirs) == 2
    for mode in theirs:
        assert min(np.max(np.abs(m.q - mode.q[order])) for m in mine) <= 1e-9
        q = mode.q
        theirs_dynamics = closed_dynamics(original, q, [0.7, -1.1], [2.0, 0.5])
        mine_dynamics = closed_dynamics(back, q[order], [0.7, -1.1], [2.0, 0.5])
        for key in ("D", "c", "g", "tau", "forces"):
            a, b = getattr(mine_dynamics, key), getattr(theirs_dynamics, key)
            assert np.allclose(a, b, rtol=1e-9, atol=1e-10), key


def test_delta_round_trip_closes_at_home(tmp_path):
    """The Delta (spherical loop joints in space, frames with rotations): its home assembly closes the
    round-tripped loops, the platform where the original's is."""
    from robotspec.loops.constraints import loop_kernel
    original, back = round_trip("delta.yaml", tmp_path)
    home = np.array([float(x) for x in original.configurations["home"]])
    order = permutation(original, back)
    values = {p.symbol: p.value for p in original.parameters}
    mine, theirs = loop_kernel(back, {}), loop_kernel(original, values)
    assert np.max(np.abs(mine.residual(home[order]))) <= 1e-12
    assert np.allclose(mine.end_effector(home[order])[0], theirs.end_effector(home)[0], atol=1e-12)
    assert [j.joint for j in back.loops.joints] == ["spherical"] * 3


@pytest.fixture(scope="module")
def five_bar_files():
    """(the five-bar's URDF text, its sidecar text naming x.urdf), written once."""
    spec = load_spec(LOOPS / "five-bar.yaml")
    return write_urdf(spec), loops_sidecar(spec, "x.urdf")


def sidecar_case(files, tmp_path, name, edit):
    """A copy of the five-bar's URDF and sidecar with ``edit(text) -> text`` applied to the sidecar."""
    urdf_text, sidecar_text = files
    folder = tmp_path / name
    folder.mkdir()
    urdf = folder / f"{name}.urdf"
    urdf.write_text(urdf_text, encoding="utf-8")
    text = edit(sidecar_text.replace("urdf: x.urdf", f"urdf: {urdf.name}"))
    (folder / f"{name}.loops.yaml").write_text(text, encoding="utf-8")
    return urdf, text


def line_of(text, fragment):
    return next(i for i, line in enumerate(text.splitlines(), 1) if fragment in line)


CASES = {   # name: (edit of the sidecar, the fragment its error's line holds, what the message says)
    "unknown-link": (lambda t: t.replace("link: link3", "link: link33"), "link: link33",
                     "'link33' is not a link of unknown-link.urdf (did you mean 'link3'"),
    "other-urdf": (lambda t: t.replace("urdf: other-urdf.urdf", "urdf: arm.urdf"), "urdf: arm.urdf",
                   "the sidecar belongs to 'arm.urdf'"),
    "actuated": (lambda t: t.replace("actuated: [q1, q2]", "actuated: [q1, q9]"), "actuated:",
                 "'q9' is not a moving joint"),
    "code": (lambda t: t.replace("xyz: [0.4, 0.0, 0.0]", "xyz: [\"__import__('os').system('true')\", 0, 0]"),
             "__import__", "xyz[0]"),
    "tag": (lambda t: t.replace("joint: revolute", "joint: !!python/object:os.system revolute"), "!!python",
            "tag '!!python/object:os.system' is not supported"),
    "type": (lambda t: t.replace("joint: revolute", "joint: hinge"), "joint: hinge", "unknown loop joint type 'hinge'"),
    "open": (lambda t: t.replace("xyz: [0.4, 0.0, 0.0]", "xyz: [3.4, 0.0, 0.0]", 1), "name: elbow",
             "loop joint 'elbow' cannot close"),
    "key": (lambda t: t + "extra: 1\n", "extra: 1", "unknown key 'extra'"),
    "many": (lambda t: t.replace("joints:\n", "joints:\n" + "- &j {name: a, joint: spherical, link: link3, to: link4}\n"
                                 + "- *j\n" * 5000), "- &j", "5002 loop joints; expected at most 64"),
}


def test_bad_sidecars_are_located_errors(five_bar_files, tmp_path):
    jobs, expected = [], []
    for name, (edit, fragment, message) in CASES.items():
        urdf, text = sidecar_case(five_bar_files, tmp_path, name, edit)
        jobs.append((urdf, ["validate"]))
        expected.append((urdf, text, fragment, message))
    huge, _ = sidecar_case(five_bar_files, tmp_path, "huge", lambda t: t + "#" * 1_000_001 + "\n")
    jobs.append((huge, ["info"]))
    results = run_all(jobs)
    for (urdf, text, fragment, message), (status, _, err) in zip(expected, results):
        sidecar, error = sidecar_path(str(urdf)), err.splitlines()[-1]    # after the reading's notes, if it read
        assert status == 2 and "Traceback" not in err, (urdf.name, err)
        assert error.startswith(f"{sidecar}:{line_of(text, fragment)}:"), (urdf.name, err)
        assert message in error, (urdf.name, err)
    status, _, err = results[-1]
    assert status == 2 and "larger than 1,000,000 bytes" in err and err.startswith(f"{sidecar_path(str(huge))}:1:1:")


def test_without_a_sidecar_the_urdf_is_a_tree(five_bar_files, tmp_path):
    """The URDF alone is the spanning tree (no loops), as before."""
    urdf = tmp_path / "tree.urdf"
    urdf.write_text(five_bar_files[0], encoding="utf-8")
    assert load_spec(urdf).loops is None
    (tmp_path / "tree.loops.yaml").write_text("robotspec_loops: 2\n", encoding="utf-8")   # now one is beside it
    with pytest.raises(SpecError, match="missing 'urdf'"):
        load_spec(urdf)
