"""Names and plain-language meanings of singular conditions, read off the joint axes.

At an example configuration on a condition the joint axes (z_j, o_j) and the
reference point p are evaluated, and the first of these tests that holds
names the condition (Spong sec. 4.10 uses the same pictures):

- wrist: two of the last three axes are parallel (for a spherical wrist, which
  meets in one point, collinear): those two joints turn the hand about the same
  line and one direction of rotation is lost;
- shoulder: p is on the axis of the first joint, or in the plane through that
  axis parallel to the second joint's axis (the shoulder-offset case): joint 1
  then moves p only in a direction the other joints also give;
- the point on another joint's axis: that joint no longer moves it;
- elbow: two parallel axes and p lie in one plane (the arm fully stretched or
  folded back: the edge of the workspace those joints reach), or three
  parallel axes lie in one plane; folded back so far that p lies on the first
  of the two axes (equal link lengths: the tip on the base axis) is the elbow
  too, "folded onto the base axis z0", where that joint does not move p at all;
- otherwise "other", with the joints whose columns become dependent and the
  direction the point cannot move in.

Each sentence names axes as the DH frames do (joint i turns about z_{i-1} in
standard DH, about z_i in modified DH), so a student can check it on a sketch.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from robotspec.algebra.canonical import expression_text
from robotspec.kinematics.model import axis_label

GEOMETRY_TOLERANCE = 1e-9  # relative to the largest distance: "on the axis", "parallel", "in the plane"
ROW_WORDS = {"vx": "x", "vy": "y", "vz": "z", "wx": "roll", "wy": "pitch", "wz": "yaw"}


def _unit(v):
    norm = np.linalg.norm(v)
    return v / norm if norm > 0 else v


def _parallel(a, b) -> bool:
    return np.linalg.norm(np.cross(a, b)) < GEOMETRY_TOLERANCE


def _joint(spec, link) -> str:
    return f"{axis_label(spec, link)} (joint {link.index})"


class _Scene:
    """The axes and the point at one configuration."""

    def __init__(self, builder, configuration):
        self.spec = builder.spec
        self.links = builder.model.axes.links
        self.z, self.o, self.p = builder.model.geometry(configuration)
        self.scale = max([1.0, float(np.linalg.norm(self.p))] + [float(np.linalg.norm(o)) for o in self.o])

    def small(self, value) -> bool:
        return abs(value) < GEOMETRY_TOLERANCE * self.scale

    def on_axis(self, i) -> bool:
        return np.linalg.norm(np.cross(self.z[i], self.p - self.o[i])) < GEOMETRY_TOLERANCE * self.scale

    def collinear(self, i, j) -> bool:
        """Parallel axes i and j through the same line."""
        return np.linalg.norm(np.cross(self.z[i], self.o[j] - self.o[i])) < GEOMETRY_TOLERANCE * self.scale

    def in_plane(self, i, j, point) -> bool | None:
        """Is ``point`` in the plane of parallel axes i and j (None: the axes coincide)?"""
        if self.collinear(i, j):
            return None
        normal = np.cross(self.z[i], self.o[j] - self.o[i])
        return self.small(float(np.dot(point - self.o[i], _unit(normal))))

    def stretched(self, i, j) -> bool:
        """Is the point beyond axis j as seen from axis i (stretched), rather than folded back?"""
        z = self.z[i]
        u = (self.o[j] - self.o[i]) - np.dot(self.o[j] - self.o[i], z) * z
        w = (self.p - self.o[j]) - np.dot(self.p - self.o[j], z) * z
        return float(np.dot(u, w)) > 0


@dataclass(frozen=True)
class _Reading:
    """What one example shows: a name and a sentence; an elbow's sentence is composed from the shapes
    of all the examples (``compose(text, shapes)``: the shapes with their places, and the shapes)."""

    name: str
    sentence: str = ""
    shape: str = ""
    compose: Callable[[str, tuple[str, ...]], str] | None = None

    def text(self, shapes: str | None = None, keys: tuple[str, ...] = ()) -> str:
        if self.compose is None:
            return self.sentence
        return self.compose(self.shape, (self.shape,)) if shapes is None else self.compose(shapes, keys)


def classify(builder, block: str, examples) -> tuple[str, str, str]:
    """(kind, name, meaning) of a condition from its examples (module docstring).

    When the examples disagree (one stretched, one with the point on an axis) the
    condition is "other" and the meaning says what each example shows.
    """
    if not examples:
        return block, "other", "no configuration on it was found to look at"
    readings = [_read(builder, example, block) for example in examples]
    name = readings[0].name
    if any(r.name != name for r in readings):
        sentences = dict.fromkeys(f"at {_where(example) or 'the example'}: {reading.text()}"
                                  for reading, example in zip(readings, examples))
        return ("wrist" if block == "wrist" else "arm"), "other", "; ".join(sentences)
    sentence = readings[0].text()
    if name == "elbow":
        where: dict[str, list[str]] = {}
        for reading, example in zip(readings, examples):
            where.setdefault(reading.shape, []).append(_where(example))
        shapes = [f"{shape} ({' or '.join(places)})" if all(places) else shape for shape, places in where.items()]
        sentence = readings[0].text(" or ".join(shapes), tuple(where))
    kind = "wrist" if name == "wrist" or block == "wrist" else "arm"
    return kind, name, sentence


def _where(example) -> str:
    """The coordinates that the example sets on the condition (those its nearby point moves)."""
    return ", ".join(f"{q} = {expression_text(v)}" for q, v in example.configuration.items()
                     if example.configuration[q] != example.nearby.get(q))


FOLDED_ONTO = "folded onto "


def _edge(point: str, shapes: tuple[str, ...]) -> str:
    """What follows an elbow's sentence: the workspace's edge, and for a point folded onto an axis, that axis."""
    onto = [shape[len(FOLDED_ONTO):] for shape in shapes if shape.startswith(FOLDED_ONTO)]
    edges = [shape for shape in shapes if not shape.startswith(FOLDED_ONTO)]
    if not onto:
        return " (the edge of the workspace they reach)"
    text = "".join(f"; folded onto {axis}, the {point} lies on that axis and turning that joint does not move it "
                   "at all" for axis in onto)
    return text + (f"; {' or '.join(edges)}, it is at the edge of the workspace they reach" if edges else "")


def _read(builder, example, block) -> _Reading:
    """What the example on the condition shows (module docstring)."""
    spec, wrist = builder.spec, builder.wrist
    scene = _Scene(builder, example.configuration)
    links = scene.links
    point = builder.model.point.name
    if block == "wrist":
        return _wrist_axes(builder, scene) or _Reading("other", "the wrist block loses rank without two wrist "
                                                                "axes lining up")
    wrist_links = set(wrist.links) if builder.method == "decoupled" else set()
    generic = _Scene(builder, builder.generics[0])
    arm = [i for i, link in enumerate(links) if link.index not in wrist_links]
    revolute = [i for i in arm if links[i].joint == "revolute" and not generic.on_axis(i)]
    parallel_pairs = [(i, j) for k, i in enumerate(revolute) for j in revolute[k + 1:]
                      if _parallel(scene.z[i], scene.z[j])]
    for i in revolute:
        if scene.on_axis(i):
            folded = next(((a, b) for a, b in parallel_pairs if i in (a, b) and not scene.collinear(a, b)), None)
            if folded is not None:
                return _elbow(spec, links, point, *folded, shape=FOLDED_ONTO + _axis_words(spec, links[i]))
            name = "shoulder" if i == 0 else "other"
            return _Reading(name, f"the {point} lies on the axis {_joint(spec, links[i])}, so turning joint "
                            f"{links[i].index} does not move it")
    if revolute and revolute[0] == 0:
        second = next((i for i in arm[1:] if links[i].joint == "revolute" and not _parallel(scene.z[0], scene.z[i])),
                      None)
        if second is not None:
            normal = _unit(np.cross(scene.z[0], scene.z[second]))
            if scene.small(float(np.dot(scene.p - scene.o[0], normal))):
                return _Reading("shoulder", f"the {point} lies in the plane through the axis "
                                f"{_joint(spec, links[0])} parallel to the axis {_joint(spec, links[second])}; the "
                                f"motion joint {links[0].index} gives it, perpendicular to that plane, is one the "
                                "other joints also give")
    for i, j in parallel_pairs:
        if scene.in_plane(i, j, scene.p):
            return _elbow(spec, links, point, i, j, shape="stretched" if scene.stretched(i, j) else "folded back")
        for k in revolute:
            if k not in (i, j) and _parallel(scene.z[i], scene.z[k]) and scene.in_plane(i, j, scene.o[k]):
                axes = f"{_joint(spec, links[i])}, {_joint(spec, links[j])} and {_joint(spec, links[k])}"
                return _Reading("elbow", shape="stretched" if scene.stretched(i, j) else "folded back",
                                compose=lambda shapes, keys: f"the parallel axes {axes} lie in one plane, so the arm "
                                f"is {shapes} and those joints move the {point} within fewer directions")
    if wrist.spherical or len(links) >= 6:
        found = _wrist_axes(builder, scene)
        if found:
            return found
    return _Reading("other", _dependence(builder, example))


def _axis_words(spec, link) -> str:
    """'the base axis z0 (joint 1)' for the first joint, 'the axis z2 (joint 3)' for another."""
    return f"the {'base ' if link.parent == 0 else ''}axis {_joint(spec, link)}"


def _elbow(spec, links, point, i, j, shape: str) -> _Reading:
    """Parallel axes i and j and the point in one plane: the arm stretched or folded (module docstring)."""
    def compose(shapes: str, keys: tuple[str, ...]) -> str:
        return (f"the arm is {shapes}: the parallel axes {_joint(spec, links[i])} and {_joint(spec, links[j])} and "
                f"the {point} lie in one plane, so joints {links[i].index} and {links[j].index} move the {point} in "
                f"the same direction{_edge(point, keys)}")
    return _Reading("elbow", shape=shape, compose=compose)


def _wrist_axes(builder, scene) -> _Reading | None:
    """Two of the last three revolute axes parallel (collinear for a spherical wrist)."""
    spec, links = builder.spec, scene.links
    last = [i for i in range(max(0, len(links) - 3), len(links)) if links[i].joint == "revolute"]
    for a, b in ((a, b) for k, a in enumerate(last) for b in last[k + 1:]):
        if _parallel(scene.z[a], scene.z[b]):
            how = "line up (collinear: both pass through the wrist centre)" if builder.wrist.spherical \
                else "are parallel"
            return _Reading("wrist", f"the wrist axes {_joint(spec, links[a])} and {_joint(spec, links[b])} {how}, "
                            "so those joints turn the hand about the same direction and one direction of rotation "
                            "is lost")
    return None


def _coincidences(builder, scene) -> list[str]:
    """Pairs of revolute axes that are collinear or parallel here but not generically."""
    spec, links = builder.spec, scene.links
    generic = _Scene(builder, builder.generics[0])
    found = []
    revolute = [i for i, link in enumerate(links) if link.joint == "revolute"]
    for k, i in enumerate(revolute):
        for j in revolute[k + 1:]:
            if not _parallel(scene.z[i], scene.z[j]) or _parallel(generic.z[i], generic.z[j]):
                continue
            found.append(f"the axes {_joint(spec, links[i])} and {_joint(spec, links[j])} are "
                         f"{'collinear, so those joints give the same motion' if scene.collinear(i, j) else 'parallel'}")
    return found


def _dependence(builder, example) -> str:
    """Axes that line up, the joints whose columns become dependent, and the direction lost."""
    spec = builder.spec
    task = builder.task(example.configuration)
    u, values, vt = np.linalg.svd(task)
    null = vt[-1]
    joints = [spec.coordinates[k].name for k in range(spec.n) if abs(null[k]) > 1e-6]
    lost = u[:, -1]
    rows = [ROW_WORDS[r] for r in builder.rows]
    direction = ", ".join(f"{w} {v:+.3g}" for w, v in zip(rows, lost) if abs(v) > 1e-6)
    lines = _coincidences(builder, _Scene(builder, example.configuration))
    if task.shape[1] == len(builder.rows):
        lines.append(f"the columns of {', '.join(joints)} become dependent")
    lines.append(f"at the example the {builder.model.point.name} cannot move along ({direction})")
    return "; ".join(lines)

