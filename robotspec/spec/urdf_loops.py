"""A URDF's loop joints read back from the sidecar beside it: NAME.urdf + NAME.loops.yaml -> a closed chain.

URDF holds only trees; ``robotspec convert`` of a closed chain writes the spanning tree as NAME.urdf and
the loop joints as NAME.loops.yaml (robotspec.convert.loops_sidecar, docs/spec-format.md "Closed chains in
URDF"). Reading NAME.urdf, every command picks up NAME.loops.yaml when it exists beside it: the sidecar is
read here into a ``loops:`` section (and its ``configurations``) appended to the URDF's spec document
(robotspec.spec.urdf_document), each line with its sidecar source, so that the spec loader checks the loops
as it checks a YAML spec's and every error is located in the sidecar.

The sidecar is untrusted input, read within the spec's bounds (MAX_SPEC_BYTES, nesting, plain YAML tags,
safe expressions): keys ``robotspec_loops`` (1), ``urdf`` (the URDF's file name: a sidecar written for
another file is refused), ``actuated`` (URDF joint names), ``joints`` (each ``name``, ``joint``, ``link``,
``origin``, ``to``, ``to_origin``, ``axis``, ``axis2`` as a spec's loop joint, ``link`` and ``to`` URDF link
names, the root link standing for the base) and ``configurations`` ({name: {joint: value}}, every moving
joint that mimics none). A link welded by fixed joints to a moving one carries its frame onto that body
(origin' = weld * origin, robotspec.spec.urdf_document.welded); the joint names become the spec's
coordinate names (robotspec.spec.urdf_document.coordinate_names).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace

import yaml

from robotspec.spec.decimals import expression_text, vector_text
from robotspec.spec.errors import Diagnostic, Location, SpecError
from robotspec.spec.loader_links import LinkReader
from robotspec.spec.loops import AXES, LOOP_JOINT_KEYS, MAX_LOOP_JOINTS
from robotspec.spec.transforms import rpy_from_rotation
from robotspec.spec.urdf_document import Bodies, SpecDocument, coordinate_names, quote, welded
from robotspec.spec.urdf_model import UrdfRobot
from robotspec.spec.urdf_reader import suggest
from robotspec.spec.yaml_nodes import BoundedYAMLReader, mark

SIDECAR_SUFFIX = ".loops.yaml"
SIDECAR_KEYS = ("robotspec_loops", "urdf", "actuated", "joints", "configurations")
SIDECAR_VERSION = 1
MAX_SIDECAR_BYTES = 1_000_000
"""A sidecar larger than this is refused before it is parsed (the spec's bound)."""


def sidecar_path(urdf_path: str) -> str:
    """NAME.urdf -> NAME.loops.yaml, beside it."""
    stem = urdf_path[:-5] if urdf_path.lower().endswith(".urdf") else urdf_path
    return stem + SIDECAR_SUFFIX


def sidecar_of(urdf_path: str) -> str | None:
    """The sidecar beside the URDF file ``urdf_path`` when one exists, else None."""
    path = sidecar_path(urdf_path)
    return path if os.path.isfile(path) else None


@dataclass(frozen=True)
class Sidecar:
    """The spec lines (``loops:`` and ``configurations:``) read from a sidecar, each line's source in it."""

    path: str
    lines: tuple[str, ...]
    sources: tuple[Location, ...]
    joints: int


class _SidecarReader(LinkReader):
    """The spec's node readers (located errors, bounded expressions) over the sidecar's nodes."""

    def __init__(self, path: str, robot: UrdfRobot):
        super().__init__(path)
        self.robot = robot
        self.bodies: Bodies = welded(robot)
        self.coordinates = coordinate_names(self.bodies.order)
        self.lines: list[str] = []
        self.sources: list[Location] = []

    def add(self, text: str, node) -> None:
        line, col = mark(node)
        self.lines.append(text)
        self.sources.append(Location(line, col, "", self.path))

    def body(self, node, what, base_allowed: bool) -> tuple[str, object] | None:
        """(the spec's body name or 'base', the link's frame in the body's frame) of a URDF link name."""
        name = self.word(node, what, "a link of the URDF")
        if name is None:
            return None
        if name not in self.robot.links:
            self.error(node, f"{what}: '{name}' is not a link of {self.urdf_name}{suggest(name, self.robot.links)}")
            return None
        body = self.bodies.body[name]
        if body == "" and not base_allowed:
            self.error(node, f"{what}: '{name}' is welded to the base; expected a link that moves (frame A's link)")
            return None
        return (body or "base"), self.bodies.weld[name]

    @property
    def urdf_name(self) -> str:
        return os.path.basename(self.robot.path)

    def frame(self, node, weld, what) -> str | None:
        """The spec text of ``origin`` (None: identity) in the body's frame: weld * origin."""
        origin, _ = self.origin(node, what)
        if origin is None:
            return None
        if origin.free_symbols:
            self.error(node, f"{what} names {', '.join(sorted(map(str, origin.free_symbols)))}; expected numbers")
            return None
        H = weld * origin
        return f"{{xyz: {vector_text(H[:3, 3])}, rpy: {vector_text(rpy_from_rotation(H[:3, :3]))}}}"

    def coordinate(self, node, what) -> str | None:
        name = self.word(node, what, "a joint of the URDF")
        if name is None:
            return None
        if name not in self.coordinates:
            moving = name in self.robot.joints and self.robot.joints[name].moving
            why = "mimics another joint" if moving else "is not a moving joint of " + self.urdf_name
            self.error(node, f"{what}: '{name}' {why}{'' if moving else suggest(name, self.coordinates)}; expected "
                       "one of " + ", ".join(self.coordinates))
            return None
        return self.coordinates[name]

    def read(self, root) -> None:
        top = self.mapping(root, SIDECAR_KEYS, "the loops sidecar")
        for required in ("robotspec_loops", "urdf", "actuated", "joints"):
            if required not in top:
                self.error(root, f"the loops sidecar: missing '{required}'")
        self.fail()
        if self.scalar(top["robotspec_loops"]) != SIDECAR_VERSION or isinstance(self.scalar(top["robotspec_loops"]), bool):
            self.error(top["robotspec_loops"], f"robotspec_loops: version {self.scalar(top['robotspec_loops'])!r} is "
                       f"not known; expected {SIDECAR_VERSION}")
        urdf = self.text(top["urdf"], "urdf")
        if urdf is not None and urdf != self.urdf_name:
            self.error(top["urdf"], f"urdf: the sidecar belongs to '{urdf}', not to {self.urdf_name}; expected the "
                       "sidecar written with this URDF")
        self.fail()
        actuated = [self.coordinate(item, f"actuated[{k}]")
                    for k, item in enumerate(self.sequence(top["actuated"], "actuated"))]
        self.add("loops:", root)
        self.add(f"  actuated: [{', '.join(a if a is not None else '?' for a in actuated)}]", top["actuated"])
        self.add("  joints:", top["joints"])
        items = self.sequence(top["joints"], "joints")
        if len(items) > MAX_LOOP_JOINTS:       # before any is read: each costs expressions
            self.error(top["joints"], f"joints: {len(items)} loop joints; expected at most {MAX_LOOP_JOINTS}")
            self.fail()
        for k, item in enumerate(items, 1):
            self.joint(item, k)
        if "configurations" in top:
            self.configurations(top["configurations"])
        self.fail()

    def joint(self, node, k: int) -> None:
        what = f"loop joint {k}"
        fields = self.mapping(node, LOOP_JOINT_KEYS, what)
        for required in ("joint", "link", "to"):
            if required not in fields:
                self.error(node, f"{what}: missing '{required}'")
        if not fields or any(key not in fields for key in ("joint", "link", "to")):
            return
        first = True

        def line(key, text):
            nonlocal first
            self.add(f"    {'- ' if first else '  '}{key}: {text}", fields.get(key, node))
            first = False
        if "name" in fields:
            name = self.word(fields["name"], f"{what} name", "a name")
            line("name", quote(name if name is not None else ""))
        kind = self.word(fields["joint"], f"{what} joint", "a loop joint type")
        line("joint", quote(kind if kind is not None else ""))
        for key, frame_key, base_allowed in (("link", "origin", False), ("to", "to_origin", True)):
            where = what if key == "link" else f"{what} to"
            found = self.body(fields[key], f"{what} {key}", base_allowed)
            if found is None:
                continue
            body, weld = found
            line(key, quote(body))
            frame = self.frame(fields.get(frame_key), weld, where)
            if frame is not None:
                line(frame_key, frame)
        for key in ("axis", "axis2"):
            if key in fields:
                axis = self.vector(fields[key], f"{what} {key}")
                if axis is not None:
                    line(key, "[" + ", ".join(expression_text(x) for x in axis) + "]")
        if kind in AXES and AXES[kind] == 0:
            for key in ("axis", "axis2"):
                if key in fields:
                    self.error(fields[key], f"{what}: a {kind} loop joint has no '{key}'")

    def configurations(self, node) -> None:
        fields = self.mapping(node, None, "configurations")
        if not fields:
            return
        self.add("configurations:", node)
        for name, value in fields.items():
            self.mapping(value, None, f"configuration '{name}'")   # a mapping, each joint once
            pairs = value.value if isinstance(value, yaml.MappingNode) else []
            values = []
            for key, entry in pairs:
                coordinate = self.coordinate(key, f"configuration '{name}'")
                number = self.expression(entry, f"configuration '{name}' {key.value}")
                if coordinate is not None and number is not None:
                    values.append(f"{coordinate}: {expression_text(number)}")
            self.add(f"  {quote(name)}: {{{', '.join(values)}}}", value)


def read_sidecar(path: str, robot: UrdfRobot) -> Sidecar:
    """The sidecar at ``path`` for ``robot`` (module docstring); SpecError with located diagnostics."""
    try:
        with open(path, "rb") as handle:
            data = handle.read(MAX_SIDECAR_BYTES + 1)
    except OSError as exc:
        raise SpecError([Diagnostic(path, 1, 1, f"cannot read the loops sidecar: {exc.strerror or exc}")]) from None
    if len(data) > MAX_SIDECAR_BYTES:
        raise SpecError([Diagnostic(path, 1, 1, f"the loops sidecar is larger than {MAX_SIDECAR_BYTES:,} bytes; "
                                    "expected a smaller file")])
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SpecError([Diagnostic(path, 1, 1, f"not UTF-8 text (byte {exc.start}); expected a YAML file")]) from None
    reader = _SidecarReader(path, robot)
    try:
        documents = list(yaml.compose_all(text, Loader=BoundedYAMLReader))
    except yaml.YAMLError as exc:
        where = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        line, col = (where.line + 1, where.column + 1) if where else (1, 1)
        raise SpecError([Diagnostic(path, line, col, "not valid YAML: "
                                    f"{getattr(exc, 'problem', None) or exc}")]) from None
    if len(documents) != 1 or documents[0] is None:
        raise SpecError([Diagnostic(path, 1, 1, "the loops sidecar: expected one YAML mapping with robotspec_loops, "
                                    "urdf, actuated and joints")])
    reader.check_tags(documents[0])
    reader.fail()
    reader.read(documents[0])
    return Sidecar(path, tuple(reader.lines), tuple(reader.sources), len(reader.sequence(
        reader.mapping(documents[0], SIDECAR_KEYS, "the loops sidecar")["joints"], "joints")))


def with_sidecar(document: SpecDocument, robot: UrdfRobot, path: str | None) -> SpecDocument:
    """``document`` with the sidecar at ``path`` (None: none) appended, and a note saying so."""
    if path is None:
        return document
    sidecar = read_sidecar(path, robot)
    note = (f"loops: {sidecar.joints} loop joint{'s' if sidecar.joints != 1 else ''} from {os.path.basename(path)} "
            "beside the URDF (URDF holds only trees)")
    text = document.text + f"# {note}\n" + "\n".join(sidecar.lines) + "\n"
    return replace(document, text=text, source_lines=document.source_lines + (1,) + sidecar.sources,
                   notes=document.notes + (note,))
