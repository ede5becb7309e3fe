"""URDF bytes -> the elements robotspec reads, streamed, bounded and refused safely.

A URDF is untrusted input. It is read by expat in chunks of :data:`CHUNK` bytes
with the protections defusedxml gives its parsers: a document type declaration
(``<!DOCTYPE>``, and so every entity declaration), an entity declaration and
an external reference are refused at their place, so nothing is fetched, no
file is opened and no entity can expand. Comments and processing instructions
are not markup and are skipped unseen.

Only the parts robotspec reads are kept (:data:`READ`): ``<robot>``, its
``<link>``, ``<joint>`` and robotspec extension elements, a link's
``<inertial>`` with its ``<origin>``, ``<mass>``, ``<inertia>``, and
everything directly inside a joint. The rest (visual and collision geometry,
``<gazebo>``, ``<transmission>``, materials) is counted and skipped, so memory
holds the robot, not the file. The work is bounded (docs/spec-format.md, "URDF
input"): at most :data:`MAX_BYTES` bytes, :data:`MAX_DEPTH` levels of elements,
:data:`MAX_ELEMENTS` elements and :data:`MAX_ATTRIBUTE` characters in an
attribute value, each refused at the element that passes it.

xacro markup (an element ``<xacro:...>``, a ``${...}`` or ``$(...)``
substitution in an attribute) is judged by where it stands: in a part
robotspec reads it is an error naming the element ("run xacro first"), in a
part it skips it is one warning (the markup is ignored with the part).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from xml.parsers import expat

from robotspec.spec.errors import Diagnostic, Location, SpecError, printable as visible_text

MAX_BYTES = 50_000_000
"""A URDF larger than this is refused (example-robot-data's largest is under 1 MB)."""
MAX_DEPTH = 64
"""Elements nested deeper than this are refused (a URDF needs 5 levels; gazebo plugins a few more)."""
MAX_ELEMENTS = 1_000_000
"""A URDF with more elements than this is refused (a link with its geometry is about ten)."""
MAX_ATTRIBUTE = 65_536
"""An attribute value longer than this many characters is refused (names and numbers need far fewer)."""
CHUNK = 1 << 20
XACRO_NAMESPACES = ("http://www.ros.org/wiki/xacro", "http://wiki.ros.org/xacro")
SUBSTITUTION = re.compile(r"\$\{|\$\(")

READ = {
    "": ("robot",),
    "robot": ("link", "joint", "robotspec_gravity", "robotspec_point_spring"),
    "link": ("inertial",),
    "inertial": ("origin", "mass", "inertia"),
    "joint": None,   # every child of a joint
}
"""Which children of a kept element robotspec reads, by the parent's tag (None: all of them)."""


def printable(text: str) -> str:
    """``text`` with every control, non-ASCII and quote character escaped as in JSON (a name from an
    untrusted file reaches a terminal, a YAML comment or an XML comment as one inert line)."""
    return json.dumps(str(text), ensure_ascii=True)[1:-1].replace("--", "-\\u002d")


def visible(text: str) -> str:
    """``text`` as a message quotes it: every character as itself but controls, format characters and
    line separators (escaped, :func:`robotspec.spec.errors.printable`) and quotes (``\\"``)."""
    return visible_text(text).replace('"', '\\"')


class Element:
    """A kept element: tag, attributes, kept children, and where it starts."""

    __slots__ = ("tag", "attrib", "children", "line", "col")

    def __init__(self, tag: str, attrib: dict, line: int, col: int):
        self.tag, self.attrib, self.children, self.line, self.col = tag, attrib, [], line, col

    def find_all(self, tag: str) -> list[Element]:
        return [child for child in self.children if child.tag == tag]

    def describe(self) -> str:
        """``<joint name="关节1">``: the tag and name as written (any script), controls and quotes escaped."""
        name = self.attrib.get("name")
        tag = printable(self.tag)
        return f'<{tag} name="{visible(name)}">' if name is not None else f"<{tag}>"

    @property
    def location(self) -> Location:
        return Location(self.line, self.col, self.describe())


@dataclass(frozen=True)
class XmlDocument:
    """The kept element tree and the warnings reading it gave (xacro markup in skipped parts)."""

    root: Element
    warnings: tuple[Diagnostic, ...]


class _Refused(Exception):
    """Raised inside an expat handler to stop the parse with one located message."""

    def __init__(self, line: int, col: int, message: str):
        super().__init__(message)
        self.line, self.col, self.message = line, col, message


class _Stream:
    """expat's handlers: the kept tree, the limits, the xacro judgement."""

    def __init__(self, parser, path: str):
        self.parser, self.path = parser, path
        self.roots: list[Element] = []
        self.stack: list[tuple[Element | None, frozenset]] = []   # (kept element or None, xacro prefixes)
        self.elements = 0
        self.skipped_xacro: list[tuple[int, int, str]] = []

    def place(self) -> tuple[int, int]:
        return self.parser.CurrentLineNumber, self.parser.CurrentColumnNumber + 1

    def refuse(self, message: str):
        raise _Refused(*self.place(), message)

    def start(self, tag: str, attrib: dict) -> None:
        line, col = self.place()
        self.elements += 1
        if self.elements > MAX_ELEMENTS:
            self.refuse(f"more than {MAX_ELEMENTS:,} elements; a URDF this large is refused (the reader's bound)")
        if len(self.stack) >= MAX_DEPTH:
            self.refuse(f"<{printable(tag[:40])}> is nested more than {MAX_DEPTH} elements deep; a URDF needs a few "
                        "levels (the reader's bound)")
        for key, value in attrib.items():
            if len(value) > MAX_ATTRIBUTE:
                self.refuse(f"<{printable(tag[:40])}>: attribute {printable(key[:40])} is {len(value):,} characters "
                            f"long; expected at most {MAX_ATTRIBUTE:,} (the reader's bound)")
        parent, prefixes = self.stack[-1] if self.stack else (None, frozenset({"xacro"}))
        declared = {key[len("xmlns:"):] for key, value in attrib.items()
                    if key.startswith("xmlns:") and value.rstrip("/#") in XACRO_NAMESPACES}
        prefixes = prefixes | declared if declared else prefixes
        kept = self.kept(parent, tag)
        element = Element(tag, attrib, line, col) if kept else None
        xacro = ":" in tag and tag.split(":", 1)[0] in prefixes
        if xacro or any(SUBSTITUTION.search(value) for value in attrib.values()):
            what = f"<{printable(tag[:60])}>" if xacro else next(
                f"<{printable(tag[:60])} {printable(key[:40])}=\"{printable(value[:40])}\">"
                for key, value in attrib.items() if SUBSTITUTION.search(value))
            if kept or (xacro and self.reads_children(parent)):
                where = f" in {parent.describe()}" if parent is not None and parent.tag != "robot" else ""
                raise _Refused(line, col, f"xacro markup {what}{where}, in a part robotspec reads; run xacro first "
                               "(xacro robot.urdf.xacro > robot.urdf) and give robotspec the URDF it writes")
            self.skipped_xacro.append((line, col, what))
        if element is not None:
            (parent.children if parent is not None else self.roots).append(element)
        self.stack.append((element, prefixes))

    def end(self, tag: str) -> None:
        self.stack.pop()

    def kept(self, parent: Element | None, tag: str) -> bool:
        """Whether robotspec reads an element ``tag`` under ``parent`` (None: at the top or under a skipped one)."""
        if parent is None:
            return not self.stack
        wanted = READ.get(parent.tag, ())
        return wanted is None or tag in wanted

    def reads_children(self, parent: Element | None) -> bool:
        """Whether an element under ``parent`` may make a part robotspec reads (a xacro macro there may)."""
        return parent is not None or not self.stack


def _refusal(name: str):
    def handler(*args):
        raise _Refused(0, 0, name)
    return handler


DEFUSED = {
    "StartDoctypeDeclHandler": "a document type declaration (<!DOCTYPE>) is not allowed",
    "EntityDeclHandler": "an entity declaration (<!ENTITY>) is not allowed",
    "UnparsedEntityDeclHandler": "an entity declaration (<!ENTITY>) is not allowed",
    "ExternalEntityRefHandler": "an external reference is not allowed",
}


def read_xml(source, path: str) -> XmlDocument:
    """The kept element tree of the URDF read from ``source`` (bytes, or a binary file object read in
    chunks); a SpecError at the place of the first problem."""
    parser = expat.ParserCreate()
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    stream = _Stream(parser, path)
    parser.StartElementHandler, parser.EndElementHandler = stream.start, stream.end
    for name, message in DEFUSED.items():
        setattr(parser, name, _refusal(message))
    read = 0
    try:
        for chunk in _chunks(source):
            read += len(chunk)
            if read > MAX_BYTES:
                raise _Refused(*stream.place(), f"the file is larger than {MAX_BYTES:,} bytes; a URDF this large is "
                               "refused (the reader's bound)")
            parser.Parse(chunk, False)
        parser.Parse(b"", True)
    except _Refused as exc:
        line, col = (exc.line, exc.col) if exc.line else stream.place()
        message = f"{exc.message}; a URDF needs none" if exc.message in DEFUSED.values() else exc.message
        raise SpecError([Diagnostic(path, line, col, message)]) from None
    except expat.ExpatError as exc:
        message = expat.ErrorString(exc.code)
        raise SpecError([Diagnostic(path, exc.lineno, exc.offset + 1, f"not well-formed XML: {message}")]) from None
    except (LookupError, ValueError) as exc:   # the encoding the XML declaration names: unknown or multi-byte
        line, col = stream.place()
        raise SpecError([Diagnostic(path, line, col, f"the XML declaration's encoding cannot be read ({exc}); "
                                    "expected UTF-8 (or a one-byte encoding such as ISO-8859-1)")]) from None
    if not stream.roots:
        raise SpecError([Diagnostic(path, 1, 1, "no XML element; expected <robot>")])
    warnings = ()
    if stream.skipped_xacro:
        line, col, what = stream.skipped_xacro[0]
        count = len(stream.skipped_xacro)
        warnings = (Diagnostic(path, line, col, f"xacro markup {what}{f' and {count - 1} more' if count > 1 else ''} "
                               "in parts robotspec does not read (geometry, gazebo, transmission, ...): ignored "
                               "with them", "warning"),)
    return XmlDocument(stream.roots[0], warnings)


def _chunks(source):
    if isinstance(source, (bytes, bytearray)):
        for start in range(0, max(len(source), 1), CHUNK):
            yield bytes(source[start:start + CHUNK])
        return
    while True:
        chunk = source.read(CHUNK)
        if not chunk:
            return
        yield chunk
