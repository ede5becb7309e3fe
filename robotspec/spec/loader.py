"""YAML bytes -> a frozen :class:`RobotSpec`; the only module that reads YAML.

The format is robotspec version 1 (docs/spec-format.md). Every value keeps the
line and column of its YAML node so that an error reads
``arm.yaml:14:12: link 3: prismatic joint's d 'l3' does not contain its variable d3``.
The loader collects every error it can find in one pass and raises them together
as a :class:`~robotspec.spec.errors.SpecError`; warnings are kept on the spec.
"""

from __future__ import annotations

import difflib
import hashlib
import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
import sympy
import yaml

from robotspec.spec.errors import Diagnostic, SpecError
from robotspec.spec.expr import SPEC_MAX_TERMS, ExpressionError, name_problem, numeric_value, parse_expression, unsmooth_part
from robotspec.spec.loops import Loops, read_loops
from robotspec.spec.transforms import rotation_transform, rpy_transform

FORMAT_VERSION = 1
CONVENTIONS = ("standard", "modified")
JOINT_TYPES = {"revolute": "revolute", "R": "revolute", "prismatic": "prismatic", "P": "prismatic"}

TOP_KEYS = ("robotspec", "name", "description", "source", "convention", "coordinates", "parameters",
            "gravity", "links", "base", "tool", "end_effector", "configurations", "springs", "loops")
LINK_KEYS = ("name", "joint", "variable", "parent", "a", "alpha", "d", "theta", "mass", "com",
             "inertia", "limits", "velocity_limit", "effort_limit", "spring", "damping", "motor", "friction",
             "origin", "axis", "value")
INERTIA_KEYS = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
TRANSFORM_KEYS = ("xyz", "rpy")
ORIGIN_KEYS = ("xyz", "rpy", "rotation")
DH_KEYS = ("a", "alpha", "d", "theta")
JOINT_SPRING_KEYS = ("k", "rest")
MOTOR_KEYS = ("inertia", "gear_ratio")
FRICTION_KEYS = ("viscous", "coulomb", "offset", "smooth")
POINT_SPRING_KEYS = ("name", "link", "point", "anchor", "k")

ANGLE_SNAP_TOLERANCE = 1e-6
RPY_SNAP_TOLERANCE = 1e-9  # a general joint's rpy decimal this close to a multiple of pi/2 is taken as it
MAX_SPEC_BYTES = 1_000_000
"""A spec larger than this is refused before it is parsed (the shipped ones are under 10 kB)."""
MAX_NESTING = 32
"""Lists and mappings nested deeper than this are refused while the YAML is read (specs need 6)."""
MAX_ERRORS = 50
"""The loader stops after this many errors (each may search the names for a suggestion)."""
_YAML = "tag:yaml.org,2002:"
SCALAR_TAGS = frozenset(_YAML + t for t in ("null", "bool", "int", "float", "str"))
COLLECTION_TAGS = frozenset(_YAML + t for t in ("seq", "map"))


@dataclass(frozen=True)
class Position:
    """1-based line and column of a YAML node."""

    line: int
    col: int


@dataclass(frozen=True)
class LocatedExpression:
    """An expression of the spec that has names in it, with its place, for checks once values are known."""

    what: str
    text: str
    expr: sympy.Expr
    position: Position


@dataclass(frozen=True)
class Parameter:
    """A declared name; ``value`` is None for a symbol that stays symbolic."""

    name: str
    symbol: sympy.Symbol
    value: sympy.Expr | None


@dataclass(frozen=True)
class JointSpring:
    """Torsional/linear joint spring: V = k/2 (q_joint - rest)^2."""

    k: sympy.Expr
    rest: sympy.Expr


@dataclass(frozen=True)
class Motor:
    """A joint-mounted motor: rotor inertia reflected through the gear ratio r adds r^2 Jm."""

    inertia: sympy.Expr
    gear_ratio: sympy.Expr


@dataclass(frozen=True)
class Friction:
    """Joint friction, a generalized force on the joint's own rate v (left-hand side, like damping):
    fv v + fc sign(v) + f0, or fc tanh(v / smooth) when ``smooth`` is given. A missing
    coefficient is None (the term is absent, not a zero parameter)."""

    viscous: sympy.Expr | None
    coulomb: sympy.Expr | None
    offset: sympy.Expr | None
    smooth: sympy.Expr | None

    def basis(self, rate, sign, tanh, convert=lambda x: x) -> dict:
        """{'viscous': v, 'coulomb': sign(v) or tanh(v / smooth), 'offset': 1} for the coefficients present.

        The friction force is sum(coefficient * basis); ``sign``, ``tanh`` and
        ``convert`` (applied to ``smooth``) come from the caller's algebra.
        """
        result = {}
        if self.viscous is not None:
            result["viscous"] = rate
        if self.coulomb is not None:
            result["coulomb"] = sign(rate) if self.smooth is None else tanh(rate / convert(self.smooth))
        if self.offset is not None:
            result["offset"] = 1
        return result

    def force(self, rate, sign, tanh, convert=lambda x: x):
        """fv v + fc sign(v) + f0 (fc tanh(v / smooth) when smooth), coefficients through ``convert``."""
        return sum(convert(getattr(self, key)) * value
                   for key, value in self.basis(rate, sign, tanh, convert).items())


@dataclass(frozen=True)
class PointSpring:
    """A linear spring of stiffness k between a point of a link and a base point:
    V = k/2 |p - p0|^2 (zero rest length), generalized force -K J^T (p - p0)."""

    name: str
    link: int
    point: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    anchor: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    k: sympy.Expr


@dataclass(frozen=True)
class Link:
    """One joint, a DH row or a general joint, and the rigid body it moves.

    A DH row: ``a`` and ``alpha`` are a_i, alpha_i (standard) or a_{i-1}, alpha_{i-1}
    (modified, Craig); ``origin`` is None. A general joint (URDF's): ``origin`` is the
    4x4 transform from the parent's frame, ``axis`` the unit axis in the frame
    after it, ``value`` the joint's displacement; a, alpha, d, theta are 0. When a
    coordinate enters the origin's xyz or rpy, ``moving_origin`` keeps them ((x, y, z),
    (roll, pitch, yaw)): the origin is then Tx Ty Tz Rz(yaw) Ry(pitch) Rx(roll), each
    factor a screw motion of its own.
    ``joint_value`` is the joint's own displacement: theta for a revolute DH joint,
    d for a prismatic one, ``value`` for a general joint. ``com`` and ``inertia``
    (about the COM) are in link i's frame.
    """

    index: int
    name: str
    joint: str
    parent: int
    a: sympy.Expr
    alpha: sympy.Expr
    d: sympy.Expr
    theta: sympy.Expr
    mass: sympy.Expr
    com: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    inertia: sympy.ImmutableMatrix
    limits: tuple[sympy.Expr, sympy.Expr] | None
    spring: JointSpring | None
    damping: sympy.Expr | None
    motor: Motor | None
    position: Position
    friction: Friction | None = None
    origin: sympy.ImmutableMatrix | None = None
    axis: tuple[sympy.Expr, sympy.Expr, sympy.Expr] | None = None
    value: sympy.Expr | None = None
    velocity_limit: sympy.Expr | None = None
    effort_limit: sympy.Expr | None = None
    moving_origin: tuple[tuple, tuple] | None = None

    @property
    def joint_value(self) -> sympy.Expr:
        if self.origin is not None:
            return self.value
        return self.theta if self.joint == "revolute" else self.d

    @property
    def is_dh(self) -> bool:
        """A DH row (not a general joint)."""
        return self.origin is None

    @property
    def has_inertia(self) -> bool:
        return self.mass != 0 or any(entry != 0 for entry in self.inertia)


@dataclass(frozen=True)
class RobotSpec:
    """A validated, immutable robot description (Pinocchio's "model")."""

    name: str
    path: str
    convention: str
    coordinates: tuple[sympy.Symbol, ...]
    parameters: tuple[Parameter, ...]
    links: tuple[Link, ...]
    gravity: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    base: sympy.ImmutableMatrix
    tool: sympy.ImmutableMatrix
    end_effector: int
    configurations: Mapping[str, tuple[sympy.Expr, ...]]
    springs: tuple[PointSpring, ...]
    description: str
    source: str
    content_hash: str
    warnings: tuple[Diagnostic, ...] = field(default=(), compare=False)
    expressions: tuple[LocatedExpression, ...] = field(default=(), compare=False, repr=False)
    loops: Loops | None = None
    """The loop joints closing the tree (robotspec.spec.loops), None for a tree."""

    @property
    def n(self) -> int:
        return len(self.coordinates)

    @property
    def coordinate_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.coordinates)

    def symbol(self, name: str) -> sympy.Symbol | None:
        """The coordinate or parameter symbol called ``name``."""
        for c in self.coordinates:
            if c.name == name:
                return c
        for p in self.parameters:
            if p.name == name:
                return p.symbol
        return None

    def parameter_values(self, overrides: Mapping[str, sympy.Expr] | None = None) -> dict:
        """{symbol: value} of every parameter that has a value, after ``overrides``."""
        values = {p.symbol: p.value for p in self.parameters if p.value is not None}
        for name, value in (overrides or {}).items():
            values[self.symbol(name)] = value
        return values

    def link_named(self, name: str) -> Link | None:
        return next((link for link in self.links if link.name == name), None)

    def chain(self, index: int) -> tuple[Link, ...]:
        """The links from the base to link ``index`` (1-based), base first."""
        links = []
        while index:
            link = self.links[index - 1]
            links.append(link)
            index = link.parent
        return tuple(reversed(links))


# ----------------------------------------------------------------------------
# Loading


def load_spec(path: str | os.PathLike) -> RobotSpec:
    """Read and validate the spec file at ``path``; a ``.urdf`` file is read as URDF (robotspec.spec.urdf)."""
    path = os.fspath(path)
    if path.endswith(".urdf"):
        from robotspec.spec.urdf import load_urdf
        return load_urdf(path)
    try:
        with open(path, "rb") as handle:
            data = handle.read(MAX_SPEC_BYTES + 1)  # bounded: /dev/zero is not a spec
    except OSError as exc:
        raise SpecError([Diagnostic(path, 1, 1, f"cannot read spec: {exc.strerror or exc}")]) from None
    return loads_spec(data, path)


def loads_spec(data: bytes | str, path: str = "<spec>") -> RobotSpec:
    """Validate YAML text ``data`` (reported as coming from ``path``)."""
    return _Loader(path, data).load()


class _Loader:
    """One pass over the YAML node tree, collecting diagnostics as it goes."""

    def __init__(self, path: str, data: bytes | str):
        self.path = path
        self.data = data if isinstance(data, bytes) else data.encode()
        self.errors: list[Diagnostic] = []
        self.warnings: list[Diagnostic] = []
        self.names: dict[str, sympy.Symbol] = {}
        self.coordinate_set: frozenset[sympy.Symbol] = frozenset()
        self.values: dict[sympy.Symbol, sympy.Expr] = {}
        self.located: list[LocatedExpression] = []
        self.coordinate_nodes: dict[sympy.Symbol, object] = {}
        self.parameter_nodes: dict[str, object] = {}

    # -- diagnostics --------------------------------------------------------
    def error(self, node, message: str, col_offset: int = 0) -> None:
        self.errors.append(self._diagnostic(node, message, col_offset, "error"))
        if len(self.errors) >= MAX_ERRORS:
            self.fail()

    def warn(self, node, message: str) -> None:
        self.warnings.append(self._diagnostic(node, message, 0, "warning"))

    def _diagnostic(self, node, message, col_offset, severity) -> Diagnostic:
        line, col = _mark(node)
        return Diagnostic(self.path, line, col + col_offset, message, severity)

    def fail(self) -> None:
        if self.errors:
            errors = sorted(set(self.errors), key=lambda d: (d.line, d.col, d.message))
            if len(self.errors) >= MAX_ERRORS:
                last = max(self.errors, key=lambda d: (d.line, d.col))
                errors.append(Diagnostic(self.path, last.line, last.col, f"stopping after {MAX_ERRORS} errors"))
            raise SpecError(errors)

    # -- entry ----------------------------------------------------------------
    def load(self) -> RobotSpec:
        if len(self.data) > MAX_SPEC_BYTES:
            raise SpecError([Diagnostic(self.path, 1, 1, f"the spec is larger than {MAX_SPEC_BYTES:,} bytes; "
                                        "expected a smaller file (the format's bound)")])
        try:
            text = self.data.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise SpecError([Diagnostic(self.path, 1, 1, f"not UTF-8 text (byte {exc.start}); expected a YAML file")]) from None
        try:
            documents = list(yaml.compose_all(text, Loader=_YAMLReader))
        except yaml.reader.ReaderError as exc:  # a character YAML does not allow; located by its offset
            before = text[:exc.position]
            line, col = before.count("\n") + 1, exc.position - (before.rfind("\n") + 1) + 1
            character = f"U+{exc.character:04X}" if isinstance(exc.character, int) else repr(exc.character)
            raise SpecError([Diagnostic(self.path, line, col, f"not valid YAML: the character {character} is not "
                                        "allowed in YAML text")]) from None
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
            line, col = (mark.line + 1, mark.column + 1) if mark else (1, 1)
            problem = getattr(exc, "problem", None) or str(exc)
            raise SpecError([Diagnostic(self.path, line, col, f"not valid YAML: {problem}")]) from None
        if len(documents) != 1 or documents[0] is None:
            count = "no" if not documents or documents[0] is None else str(len(documents))
            raise SpecError([Diagnostic(self.path, 1, 1, f"found {count} YAML documents; expected one mapping with "
                                        "'robotspec', 'convention' and 'links'")])
        root = documents[0]
        self.check_tags(root)
        self.fail()
        if not isinstance(root, yaml.MappingNode):
            self.error(root, f"the spec is {_kind(root)}; expected a mapping with 'robotspec', 'convention' and 'links'")
            self.fail()
        top = self.mapping(root, TOP_KEYS, "the spec")
        for required in ("robotspec", "links"):
            if required not in top:
                self.error(root, f"missing required key '{required}'")
        if "convention" not in top and "links" in top and _has_dh_link(top["links"]):
            self.error(root, "missing required key 'convention' (some link is a DH row); expected "
                       "convention: standard or modified")
        self.fail()
        return self.build(root, top)

    def check_tags(self, root) -> None:
        """Plain YAML only: text, numbers, booleans, null, lists and mappings.

        A node tagged otherwise (``!foo``, ``!!python/...``, ``!!timestamp``,
        ``!!set``, a ``<<`` merge key) is an error, and so is a scalar whose
        tag does not fit its text (``!!int abc``, ``!!bool maybe``): every
        scalar is constructed here, once, inside the error handling, so that
        no later reader meets one that fails.
        """
        seen, stack = set(), [root]
        while stack:
            node = stack.pop()
            if id(node) in seen:
                continue
            seen.add(id(node))
            allowed = SCALAR_TAGS if isinstance(node, yaml.ScalarNode) else COLLECTION_TAGS
            if node.tag == _YAML + "merge":
                self.error(node, "merge keys (<<) are not supported; write the keys out")
            elif node.tag not in allowed:
                tag = "!!" + node.tag[len(_YAML):] if node.tag.startswith(_YAML) else node.tag
                self.error(node, f"tag '{tag}' is not supported; expected plain YAML values (text, numbers, "
                           "true/false, null, lists, mappings)")
            elif isinstance(node, yaml.ScalarNode):
                try:
                    _scalar_value(node)
                except Exception:  # noqa: BLE001 - any failure of YAML's constructors is the spec's error
                    self.error(node, f"'{_clip(node.value)}' is not a valid !!{node.tag[len(_YAML):]}; expected "
                               + _TAG_EXPECTS[node.tag])
            if isinstance(node, yaml.MappingNode):
                stack.extend(item for pair in node.value for item in pair)
            elif isinstance(node, yaml.SequenceNode):
                stack.extend(node.value)

    def build(self, root, top) -> RobotSpec:
        version = self.scalar(top["robotspec"])
        if type(version) is not int:
            self.error(top["robotspec"], f"'robotspec' is {_kind(top['robotspec'])}; expected the format version "
                       f"{FORMAT_VERSION}")
        elif version != FORMAT_VERSION:
            self.error(top["robotspec"], f"unsupported format version {version!r}; expected robotspec: {FORMAT_VERSION}")
        convention = self.word(top["convention"], "'convention'", "'standard' or 'modified'") \
            if "convention" in top else "general"
        if "convention" in top and convention is not None and convention not in CONVENTIONS:
            close = difflib.get_close_matches(str(convention), CONVENTIONS, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            self.error(top["convention"], f"unknown convention {convention!r}{hint}; expected 'standard' or 'modified'")
        name = self.text(top.get("name"), "name") or _stem(self.path)
        description = self.text(top.get("description"), "description") or ""
        source = self.text(top.get("source"), "source") or ""

        parameters = self.parameters(top.get("parameters"))
        self.values = {p.symbol: p.value for p in parameters if p.value is not None}
        link_nodes = self.sequence(top["links"], "links")
        if not link_nodes and isinstance(top["links"], yaml.SequenceNode):
            self.error(top["links"], "'links' is empty; expected at least one link")
            self.fail()
        link_maps = [self.mapping(node, LINK_KEYS, f"link {i}") if isinstance(node, yaml.MappingNode)
                     else self.not_mapping(node, f"link {i}") for i, node in enumerate(link_nodes, 1)]
        coordinates, explicit = self.coordinates(top.get("coordinates"), link_maps)
        self.coordinate_set = frozenset(coordinates)
        self.check_output_names(coordinates, link_maps)
        if "g" not in self.names:
            g = sympy.Symbol("g", real=True)
            parameters.append(Parameter("g", g, sympy.Float(9.81)))
            self.names["g"] = g
        self.fail()

        values = self.values
        links = self.links(link_nodes, link_maps, coordinates, explicit, values)
        if explicit and not self.errors:  # an entry refused above would make a coordinate look unused
            self.check_coordinates_used(coordinates, links)
        gravity = self.vector(top["gravity"], "gravity") if "gravity" in top else (
            sympy.Integer(0), sympy.Integer(0), -self.names["g"])
        base = self.transform(top.get("base"), "base")
        tool = self.transform(top.get("tool"), "tool")
        end_effector = len(links)
        if "end_effector" in top:
            wanted = self.word(top["end_effector"], "'end_effector'", "a link's name")
            names = [link.name for link in links]
            if wanted in names:
                end_effector = names.index(wanted) + 1
            elif wanted is not None:
                self.error(top["end_effector"], f"end_effector {wanted!r} is not a link{_suggest(str(wanted), names)}; "
                           "expected one of " + ", ".join(names))
        springs = self.point_springs(top.get("springs"), links)
        loops = read_loops(self, top.get("loops"), links, coordinates)
        self.fail()
        configurations = self.configurations(top.get("configurations"), coordinates, links, values)
        self.fail()
        return RobotSpec(
            name=str(name), path=self.path, convention=convention, coordinates=tuple(coordinates),
            parameters=tuple(parameters), links=tuple(links), gravity=gravity, base=base, tool=tool,
            end_effector=end_effector, configurations=MappingProxyType(configurations),
            springs=tuple(springs), description=description, source=source,
            content_hash=hashlib.sha256(self.data).hexdigest(), warnings=tuple(self.warnings),
            expressions=tuple(self.located), loops=loops)

    # -- generic node readers -------------------------------------------------
    def mapping(self, node, allowed, what) -> dict:
        """{key: value node} of a mapping node; unknown or repeated keys are errors."""
        if not isinstance(node, yaml.MappingNode):
            self.not_mapping(node, what)
            return {}
        result = {}
        for key_node, value_node in node.value:
            key = self.scalar(key_node)
            if not isinstance(key, str):
                expected = "a name" if allowed is None else "one of " + ", ".join(allowed)
                self.error(key_node, f"{what}: key {_kind(key_node)} is not a name; expected {expected}")
            elif key in result:
                self.error(key_node, f"{what}: key '{key}' appears twice")
            elif allowed is not None and key not in allowed:
                self.error(key_node, f"{what}: unknown key '{key}'{_suggest(key, allowed)}; expected one of "
                           + ", ".join(allowed))
            else:
                result[key] = value_node
        return result

    def not_mapping(self, node, what) -> dict:
        self.error(node, f"{what} is {_kind(node)}; expected a mapping")
        return {}

    def sequence(self, node, what) -> list:
        if not isinstance(node, yaml.SequenceNode):
            self.error(node, f"'{what}' is {_kind(node)}; expected a list")
            return []
        return list(node.value)

    def scalar(self, node):
        return _scalar_value(node)

    def word(self, node, what, expected) -> str | None:
        """A name written as a scalar (a link's name, a joint type), as text; None with an error otherwise."""
        value = self.scalar(node)
        if value is None or isinstance(value, bool) or not isinstance(value, (str, int, float)):
            self.error(node, f"{what} is {_kind(node)}; expected {expected}")
            return None
        return str(value)

    def text(self, node, what) -> str | None:
        if node is None:
            return None
        value = self.scalar(node)
        if not isinstance(value, (str, int, float)) or isinstance(value, bool):
            self.error(node, f"'{what}' is {_kind(node)}; expected text")
            return None
        return str(value)

    def expression(self, node, what, names=None, constant=True) -> sympy.Expr | None:
        """A safe expression from a scalar node, or None (error recorded).

        A ``constant`` (everything but a DH row's a, alpha, d, theta) may not
        depend on the coordinates.
        """
        if not isinstance(node, yaml.ScalarNode):
            self.error(node, f"{what} is {_kind(node)}; expected an expression")
            return None
        value = self.scalar(node)
        if value is None:
            self.error(node, f"{what} is empty; expected an expression")
            return None
        try:
            result = parse_expression(value, self.names if names is None else names, SPEC_MAX_TERMS)
        except ExpressionError as exc:
            self.error(node, f"{what}: {exc}", exc.col if _is_plain(node) else 0)
            return None
        moving = sorted(str(s) for s in result.free_symbols & self.coordinate_set) if constant else []
        if moving:
            self.error(node, f"{what} depends on the coordinate{'s' if len(moving) > 1 else ''} {', '.join(moving)}; "
                       "expected a constant (numbers and parameters)")
            return None
        rough = unsmooth_part(result, self.coordinate_set) if not constant else None
        if rough is not None:
            self.error(node, f"{what}: {sympy.sstr(rough)} is not defined and smooth for every value of the "
                       "coordinates; expected them only in + - *, whole powers, sin, cos, atan and exp")
            return None
        if result.free_symbols:
            try:
                numeric_value(result, self.values)
            except ExpressionError as exc:
                self.error(node, f"{what}: '{_clip(str(value), 60)}' is not a finite real value with the parameters' "
                           f"values: {exc}")
                return None
            line, col = _mark(node)
            self.located.append(LocatedExpression(what, str(value), result, Position(line, col)))
        return result

    def vector(self, node, what, size=3, constant=True) -> tuple | None:
        """``size`` expressions from a list node (constant ones unless ``constant`` is False), or
        None (error recorded)."""
        items = self.sequence(node, what)
        if isinstance(node, yaml.SequenceNode) and len(items) != size:
            self.error(node, f"'{what}' has {len(items)} entries; expected {size}")
            return None
        values = [self.expression(item, f"{what}[{i}]", constant=constant) for i, item in enumerate(items)]
        if not items or any(v is None for v in values):
            return None
        return tuple(values)

    # -- sections ---------------------------------------------------------------
    def parameters(self, node) -> list[Parameter]:
        params = []
        if node is None:
            return params
        for key, value_node in self.mapping(node, None, "parameters").items():
            problem = name_problem(key)
            if problem:
                self.error(value_node, f"parameter name '{key}' {problem}")
                continue
            symbol = sympy.Symbol(key, real=True)
            value = None
            if not (isinstance(value_node, yaml.ScalarNode) and self.scalar(value_node) is None):
                value = self.expression(value_node, f"parameter '{key}'", names={})
                if value is not None and not value.is_number:
                    self.error(value_node, f"parameter '{key}': value must be a number")
                    value = None
            self.names[key] = symbol
            self.parameter_nodes[key] = value_node
            params.append(Parameter(key, symbol, value))
        return params

    def coordinates(self, node, link_maps) -> tuple[list[sympy.Symbol], bool]:
        """The generalized coordinates: declared, or each joint's variable (q<i>)."""
        if node is not None:
            symbols = []
            for item in self.sequence(node, "coordinates"):
                name = self.scalar(item)
                problem = name_problem(name)
                if problem:
                    self.error(item, f"coordinate {_quote(item)} {problem}")
                elif name in self.names:
                    self.error(item, f"coordinate '{name}' is declared twice (or is also a parameter)")
                else:
                    symbol = sympy.Symbol(name, real=True)
                    self.names[name] = symbol
                    self.coordinate_nodes[symbol] = item
                    symbols.append(symbol)
            if not symbols and isinstance(node, yaml.SequenceNode) and not node.value:
                self.error(node, "'coordinates' is empty; expected a list of names")
            return symbols, True
        symbols = []
        for i, link in enumerate(link_maps, 1):
            variable_node = link.get("variable")
            name = self.scalar(variable_node) if variable_node is not None else f"q{i}"
            problem = name_problem(name)
            if problem:
                self.error(variable_node, f"link {i}: variable {_quote(variable_node)} {problem}")
                continue
            if name in self.names:
                self.error(variable_node if variable_node is not None else link.get("joint"),
                           f"link {i}: variable '{name}' is already declared (as a parameter or another joint's variable)")
                continue
            symbol = sympy.Symbol(name, real=True)
            self.names[name] = symbol
            symbols.append(symbol)
        return symbols, False

    def links(self, link_nodes, link_maps, coordinates, explicit, values) -> list[Link]:
        names: dict[str, int] = {}
        ordered = []
        for i, (node, fields) in enumerate(zip(link_nodes, link_maps), 1):
            name = self.text(fields.get("name"), f"link {i} name") or f"link{i}"
            if name in names:
                self.error(fields.get("name", node), f"link {i}: name '{name}' is already used by link {names[name]}")
            names.setdefault(name, i)
            ordered.append(name)
        links = []
        for i, (node, fields) in enumerate(zip(link_nodes, link_maps), 1):
            links.append(self.link(i, ordered[i - 1], node, fields, names, coordinates, explicit, values))
        self.check_tree(links, link_nodes, link_maps)
        return links

    def link(self, i, name, node, fields, names, coordinates, explicit, values) -> Link:
        what = f"link {i}"
        joint_node = fields.get("joint")
        joint = None
        if joint_node is None:
            self.error(node, f"{what}: missing 'joint'; expected revolute or prismatic")
        else:
            raw = self.word(joint_node, f"{what} joint", "revolute, prismatic, R or P")
            joint = JOINT_TYPES.get(raw)
            if raw is not None and joint is None:
                close = difflib.get_close_matches(str(raw), list(JOINT_TYPES), n=1)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                self.error(joint_node, f"{what}: unknown joint type {raw!r}{hint}; expected revolute, prismatic, R or P")
        if explicit and "variable" in fields:
            self.error(fields["variable"], f"{what}: 'variable' cannot be used with 'coordinates'; "
                       "write theta or d in terms of the coordinates")
        variable = None if explicit else (coordinates[i - 1] if i - 1 < len(coordinates) else None)
        general = None
        if "origin" in fields or "axis" in fields or "value" in fields:
            general = self.general_joint(node, fields, what, joint, variable, explicit, coordinates)

        row = {}
        for key in ("a", "alpha", "d", "theta"):
            row[key] = self.expression(fields[key], f"{what} {key}", constant=False) if key in fields \
                else sympy.Integer(0)
        own = "theta" if joint == "revolute" else "d"
        if general is None and joint is not None and variable is not None:
            if own not in fields:
                row[own] = variable
            elif row[own] is not None and not row[own].has(variable):
                self.error(fields[own], f"{what}: {joint} joint's {own} '{self.scalar(fields[own])}' does not contain "
                           f"its variable {variable}")
            elif row[own] is not None and row[own].free_symbols & self.coordinate_set - {variable}:
                others = sorted(str(c) for c in row[own].free_symbols & self.coordinate_set - {variable})
                self.error(fields[own], f"{what}: {own} depends on {', '.join(others)}, another joint's variable; "
                           "declare 'coordinates' to write a joint in terms of others (see \"Joint variables\")")
        for key in ("a", "alpha", "d", "theta"):
            other = "d" if joint == "revolute" else "theta"
            if row[key] is not None and key in ("a", "alpha", other) and row[key].free_symbols & self.coordinate_set:
                if not explicit:
                    self.error(fields[key], f"{what}: {key} depends on a joint variable; only the joint's own "
                               f"{own} may (declare 'coordinates' for coupled joints)")
        if general is None and explicit and joint is not None and row[own] is not None \
                and not row[own].free_symbols & self.coordinate_set:
            self.error(fields.get(own, node), f"{what}: {joint} joint's {own} does not depend on any coordinate")
        for key in ("alpha", "theta"):
            if key in fields and row[key] is not None:
                self.check_angle(fields[key], row[key], f"{what} {key}")

        mass = self.expression(fields["mass"], f"{what} mass") if "mass" in fields else sympy.Integer(0)
        if mass is not None:
            numeric = _numeric(mass, values)
            if numeric is not None and numeric < 0:
                self.error(fields["mass"], f"{what}: mass is negative ({numeric:g}); expected a mass >= 0")
        com = self.vector(fields["com"], f"{what} com") if "com" in fields else (sympy.Integer(0),) * 3
        inertia = self.inertia(fields.get("inertia"), what, values)
        limits = self.limits(fields.get("limits"), what, values)
        velocity_limit, effort_limit = (self.rate_limit(fields.get(key), what, key, values)
                                        for key in ("velocity_limit", "effort_limit"))
        parent = i - 1
        if "parent" in fields:
            wanted = self.word(fields["parent"], f"{what} parent", "a link name or 'base'")
            if wanted in ("base", "0"):
                parent = 0
            elif wanted in names:
                parent = names[wanted]
            elif wanted is not None:
                self.error(fields["parent"], f"{what}: parent {wanted!r} is not a link{_suggest(str(wanted), list(names))}; "
                           "expected 'base' or one of " + ", ".join(names))
        spring = self.joint_spring(fields.get("spring"), what)
        damping = self.expression(fields["damping"], f"{what} damping") if "damping" in fields else None
        motor = self.motor(fields.get("motor"), what)
        friction = self.friction(fields.get("friction"), what, values)
        line, col = _mark(node)
        origin, axis, value, moving_origin = general if general is not None else (None, None, None, None)
        return Link(index=i, name=name, joint=joint or "revolute",
                    parent=parent, a=row["a"], alpha=row["alpha"], d=row["d"], theta=row["theta"], mass=mass,
                    com=com, inertia=inertia, limits=limits, spring=spring, damping=damping, motor=motor,
                    position=Position(line, col), friction=friction, origin=origin, axis=axis, value=value,
                    velocity_limit=velocity_limit, effort_limit=effort_limit, moving_origin=moving_origin)

    def general_joint(self, node, fields, what, joint, variable, explicit, coordinates):
        """(origin 4x4, unit axis, value, moving origin's (xyz, rpy) or None) of a general joint
        (docs/spec-format.md, "General joints")."""
        for key in DH_KEYS:
            if key in fields:
                self.error(fields[key], f"{what}: '{key}' is a DH entry; a general joint (origin, axis) has none")
        origin, moving_origin = self.origin(fields.get("origin"), what)
        axis = None
        if "axis" not in fields:
            self.error(node, f"{what}: missing 'axis'; expected the joint axis [x, y, z] of a general joint")
        else:
            vector = self.vector(fields["axis"], f"{what} axis")
            if vector is not None:
                axis = _unit_axis(vector)
                if axis is None:
                    self.error(fields["axis"], f"{what}: axis is the zero vector; expected a nonzero [x, y, z]")
        value = variable
        if explicit:
            if "value" not in fields:
                self.error(node, f"{what}: missing 'value'; with 'coordinates' a general joint gives its "
                           "displacement as an expression of them")
            else:
                value = self.expression(fields["value"], f"{what} value", constant=False)
                if value is not None and not value.free_symbols & set(coordinates):
                    self.error(fields["value"], f"{what}: {joint or 'the'} joint's value does not depend on any "
                               "coordinate")
                elif value is not None and joint == "revolute":
                    self.check_angle(fields["value"], value, f"{what} value")
        elif "value" in fields:
            self.error(fields["value"], f"{what}: 'value' needs 'coordinates'; without them the joint's value "
                       "is its variable")
        if origin is None or axis is None or value is None:
            return sympy.ImmutableMatrix.eye(4), (sympy.Integer(0), sympy.Integer(0), sympy.Integer(1)), \
                value if value is not None else sympy.Integer(0), None
        return origin, axis, value, moving_origin

    def origin(self, node, what) -> tuple[sympy.ImmutableMatrix | None, tuple | None]:
        """{xyz, rpy | rotation} -> (Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll), or Trans(xyz) with R; and
        (xyz, rpy) when a coordinate enters them, else None). A rotation matrix is constant."""
        if node is None:
            return sympy.ImmutableMatrix.eye(4), None
        fields = self.mapping(node, ORIGIN_KEYS, f"{what} origin")
        zero = (sympy.Integer(0),) * 3
        xyz = self.vector(fields["xyz"], f"{what} origin xyz", constant=False) if "xyz" in fields else zero
        if "rpy" in fields and "rotation" in fields:
            self.error(fields["rotation"], f"{what} origin: both 'rpy' and 'rotation'; expected one of them")
            return None, None
        if "rotation" in fields:
            rotation = self.rotation(fields["rotation"], f"{what} origin rotation")
            if xyz is None or rotation is None:
                return None, None
            if any(x.free_symbols & self.coordinate_set for x in xyz):
                self.error(fields["xyz"], f"{what} origin: xyz moves with the coordinates beside a rotation matrix; "
                           "expected rpy with a moving origin")
                return None, None
            return rotation_transform(xyz, rotation), None
        rpy = self.vector(fields["rpy"], f"{what} origin rpy", constant=False) if "rpy" in fields else zero
        if xyz is None or rpy is None:
            return None, None
        rpy = tuple(self.snap_angle(fields["rpy"].value[k], angle, f"{what} origin rpy[{k}]")
                    for k, angle in enumerate(rpy)) if "rpy" in fields else rpy
        for key, entries in (("xyz", xyz), ("rpy", rpy)):
            for k, entry in enumerate(entries):
                if any(entry.diff(q).free_symbols & self.coordinate_set for q in entry.free_symbols & self.coordinate_set):
                    self.error(fields[key].value[k], f"{what} origin {key}[{k}] = {sympy.sstr(entry)} is not affine in "
                               "the coordinates; expected a constant plus a linear combination of them")
                    return None, None
        moving = any(x.free_symbols & self.coordinate_set for x in (*xyz, *rpy))
        return rpy_transform(xyz, rpy), ((tuple(xyz), tuple(rpy)) if moving else None)

    def snap_angle(self, node, value, what) -> sympy.Expr:
        """A decimal within RPY_SNAP_TOLERANCE of a multiple of pi/2 becomes that multiple, with a warning."""
        replacements = {}
        for atom in value.atoms(sympy.Float):
            nearest = round(float(atom) / (math.pi / 2))
            if abs(float(atom) - nearest * math.pi / 2) <= RPY_SNAP_TOLERANCE:
                exact = sympy.Rational(nearest, 2) * sympy.pi
                replacements[atom] = exact
                if float(atom) != 0:
                    self.warn(node, f"{what}: {float(atom)!r} is within {RPY_SNAP_TOLERANCE:g} of {exact}; taken as "
                              f"{sympy.sstr(exact)} (write {sympy.sstr(exact)} for the exact value)")
        snapped = value.xreplace(replacements) if replacements else value
        self.check_angle(node, snapped, what)
        return snapped

    def rotation(self, node, what):
        """A 3x3 rotation matrix of constant expressions; orthonormal with det +1 when numeric."""
        rows = node.value if isinstance(node, yaml.SequenceNode) else None
        if rows is None or len(rows) != 3 or any(not isinstance(r, yaml.SequenceNode) or len(r.value) != 3
                                                 for r in rows):
            self.error(node, f"{what} is not a 3x3 matrix; expected [[r11, r12, r13], [r21, r22, r23], [r31, r32, r33]]")
            return None
        entries = [[self.expression(e, f"{what}[{r}][{c}]") for c, e in enumerate(row.value)]
                   for r, row in enumerate(rows)]
        if any(e is None for row in entries for e in row):
            return None
        matrix = sympy.Matrix(entries)
        numeric = _numeric_matrix(matrix, {}) if not matrix.free_symbols else None
        if numeric is not None and (np.max(np.abs(numeric @ numeric.T - np.eye(3))) > 1e-9
                                    or abs(np.linalg.det(numeric) - 1) > 1e-9):
            self.error(node, f"{what} is not a rotation (R R^T = I and det R = 1 within 1e-9)")
            return None
        return matrix
    def check_angle(self, node, value, what) -> None:
        """Warn when a float in an angle is within 1e-6 of a multiple of pi/2."""
        for atom in value.atoms(sympy.Float):
            nearest = round(float(atom) / (math.pi / 2))
            if float(atom) != 0 and abs(float(atom) - nearest * math.pi / 2) <= ANGLE_SNAP_TOLERANCE:
                exact = sympy.Rational(nearest, 2) * sympy.pi
                self.warn(node, f"{what}: {float(atom)!r} is within {ANGLE_SNAP_TOLERANCE:g} of {exact}; "
                          f"write {sympy.sstr(exact)} for the exact value")

    def inertia(self, node, what, values) -> sympy.ImmutableMatrix:
        zero = sympy.Integer(0)
        if node is None:
            return sympy.ImmutableMatrix.zeros(3, 3)
        if isinstance(node, yaml.MappingNode):
            fields = self.mapping(node, INERTIA_KEYS, f"{what} inertia")
            c = {key: self.expression(fields[key], f"{what} inertia {key}") if key in fields else zero
                 for key in INERTIA_KEYS}
            if any(v is None for v in c.values()):
                return sympy.ImmutableMatrix.zeros(3, 3)
            matrix = sympy.ImmutableMatrix([[c["ixx"], c["ixy"], c["ixz"]], [c["ixy"], c["iyy"], c["iyz"]],
                                            [c["ixz"], c["iyz"], c["izz"]]])
        elif isinstance(node, yaml.SequenceNode):
            rows = node.value
            if len(rows) != 3 or any(not isinstance(r, yaml.SequenceNode) or len(r.value) != 3 for r in rows):
                shape = f"{len(rows)} rows" if len(rows) != 3 else "rows that are not 3 long"
                self.error(node, f"{what}: inertia has {shape}; expected a 3x3 matrix or "
                           "{ixx, iyy, izz, ixy, ixz, iyz}")
                return sympy.ImmutableMatrix.zeros(3, 3)
            entries = [[self.expression(e, f"{what} inertia[{r}][{c}]") for c, e in enumerate(row.value)]
                       for r, row in enumerate(rows)]
            if any(e is None for row in entries for e in row):
                return sympy.ImmutableMatrix.zeros(3, 3)
            matrix = sympy.ImmutableMatrix(entries)
            if any(sympy.simplify(matrix[r, c] - matrix[c, r]) != 0 for r in range(3) for c in range(r)):
                self.error(node, f"{what}: inertia is not symmetric; expected I[r][c] == I[c][r]")
                return sympy.ImmutableMatrix.zeros(3, 3)
        else:
            self.error(node, f"{what}: inertia is {_kind(node)}; expected a 3x3 matrix or {{ixx, iyy, izz, ...}}")
            return sympy.ImmutableMatrix.zeros(3, 3)
        numeric = _numeric_matrix(matrix, values)
        if numeric is not None:
            eigenvalues = np.linalg.eigvalsh(numeric)
            scale = max(1e-12, float(np.max(np.abs(eigenvalues))))
            if eigenvalues.min() < -1e-9 * scale:
                self.warn(node, f"{what}: inertia is not positive semi-definite (principal moments "
                          f"{', '.join(f'{e:.6g}' for e in eigenvalues)})")
            else:
                a, b, c = sorted(eigenvalues)
                planar = a <= 1e-12 * scale and b <= 1e-12 * scale  # a planar model's lone izz
                if a + b < c - 1e-9 * scale and not planar:
                    self.warn(node, f"{what}: inertia breaks the triangle inequality (principal moments "
                              f"{a:.6g} + {b:.6g} < {c:.6g}); no rigid body has these moments")
        return matrix

    def limits(self, node, what, values):
        if node is None:
            return None
        pair = self.vector(node, f"{what} limits", size=2)
        if pair is None:
            return None
        lo, hi = (_numeric(v, values) for v in pair)
        if lo is not None and hi is not None and lo > hi:
            self.error(node, f"{what}: limits [{lo:g}, {hi:g}] have lo > hi; expected [lo, hi] with lo <= hi")
        return pair

    def rate_limit(self, node, what, key, values):
        """A ``velocity_limit`` (|qd| bound, rad/s or m/s) or ``effort_limit`` (|tau| bound, N m or N):
        a constant expression, >= 0 once its parameters have values; None when absent."""
        if node is None:
            return None
        bound = self.expression(node, f"{what} {key}")
        number = _numeric(bound, values)
        if number is not None and not 0 <= number < math.inf:
            self.error(node, f"{what}: {key} is {number:g}; expected a finite bound >= 0")
        return bound

    def joint_spring(self, node, what):
        if node is None:
            return None
        fields = self.mapping(node, JOINT_SPRING_KEYS, f"{what} spring")
        if "k" not in fields:
            self.error(node, f"{what} spring: missing 'k' (stiffness)")
            return None
        k = self.expression(fields["k"], f"{what} spring k")
        rest = self.expression(fields["rest"], f"{what} spring rest") if "rest" in fields else sympy.Integer(0)
        return JointSpring(k, rest) if k is not None and rest is not None else None

    def motor(self, node, what):
        if node is None:
            return None
        fields = self.mapping(node, MOTOR_KEYS, f"{what} motor")
        if "inertia" not in fields:
            self.error(node, f"{what} motor: missing 'inertia' (rotor inertia Jm)")
            return None
        inertia = self.expression(fields["inertia"], f"{what} motor inertia")
        ratio = self.expression(fields["gear_ratio"], f"{what} motor gear_ratio") if "gear_ratio" in fields \
            else sympy.Integer(1)
        return Motor(inertia, ratio) if inertia is not None and ratio is not None else None

    def friction(self, node, what, values):
        if node is None:
            return None
        fields = self.mapping(node, FRICTION_KEYS, f"{what} friction")
        if isinstance(node, yaml.MappingNode) and not fields.keys() & {"viscous", "coulomb", "offset"}:
            self.error(node, f"{what} friction: expected at least one of viscous, coulomb, offset")
            return None
        entries = {key: self.expression(fields[key], f"{what} friction {key}") if key in fields else None
                   for key in FRICTION_KEYS}
        if any(entries[key] is None for key in fields):
            return None
        if entries["smooth"] is not None:
            if entries["coulomb"] is None:
                self.error(fields["smooth"], f"{what} friction: 'smooth' needs 'coulomb' (it smooths fc sign(v) "
                           "into fc tanh(v / smooth))")
                return None
            number = _numeric(entries["smooth"], values)
            if number is not None and number <= 0:
                self.error(fields["smooth"], f"{what} friction: smooth is {number:g}; expected a velocity > 0")
                return None
        return Friction(entries["viscous"], entries["coulomb"], entries["offset"], entries["smooth"])

    def transform(self, node, what) -> sympy.ImmutableMatrix:
        """{xyz, rpy} -> T(xyz) Rz(yaw) Ry(pitch) Rx(roll)."""
        if node is None:
            return sympy.ImmutableMatrix.eye(4)
        fields = self.mapping(node, TRANSFORM_KEYS, what)
        zero = (sympy.Integer(0),) * 3
        xyz = self.vector(fields["xyz"], f"{what} xyz") if "xyz" in fields else zero
        rpy = self.vector(fields["rpy"], f"{what} rpy") if "rpy" in fields else zero
        if xyz is None or rpy is None:
            return sympy.ImmutableMatrix.eye(4)
        return rpy_transform(xyz, rpy)

    def check_output_names(self, coordinates, link_maps) -> None:
        """No name may read like a symbol of the output: ``c1``/``s23`` (cos q1, sin(q2 + q3) abbreviated)
        or ``q1_dot``/``q1_ddot`` (the velocities and accelerations of the equations of motion)."""
        derived = {f"{c}{suffix}": (c, word) for c in coordinates
                   for suffix, word in (("_dot", "velocity"), ("_ddot", "acceleration"))}
        position = {c.name: i for i, c in enumerate(coordinates)}
        for name, symbol in self.names.items():
            node = self.parameter_nodes.get(name) or self.coordinate_nodes.get(symbol)
            if node is None:  # a joint's variable: at its link's 'variable' or 'joint'
                index = position.get(name)
                fields = link_maps[index] if index is not None and index < len(link_maps) else {}
                node = fields.get("variable", fields.get("joint"))
            if re.fullmatch(r"[cs][1-9][0-9]*", name):
                self.error(node, f"name '{name}' reads like the output's abbreviation {name} = "
                           f"{'cos' if name[0] == 'c' else 'sin'}(...) of the coordinates; expected another name")
            elif name in derived:
                coordinate, word = derived[name]
                self.error(node, f"name '{name}' is the name of {coordinate}'s {word} in the equations of motion; "
                           "expected another name")

    def check_coordinates_used(self, coordinates, links) -> None:
        """Every declared coordinate moves some link: an unused one would be a zero Jacobian column."""
        used = set()
        for link in links:
            moving_origin = (*link.moving_origin[0], *link.moving_origin[1]) if link.moving_origin else ()
            for entry in (link.a, link.alpha, link.d, link.theta, link.value, *moving_origin):
                if entry is not None:
                    used |= entry.free_symbols
        for coordinate in coordinates:
            if coordinate not in used:
                self.error(self.coordinate_nodes[coordinate], f"coordinate '{coordinate}' is declared but no link's "
                           "a, alpha, d, theta, value or origin uses it; expected every coordinate to move a joint")

    def check_tree(self, links, link_nodes, link_maps) -> None:
        """Every parent chain reaches the base; linear in the links (a link known to reach it ends a walk)."""
        rooted = {0}
        for link in links:
            seen, path, index = set(), [], link.index
            while index not in rooted and index not in seen:
                seen.add(index)
                path.append(index)
                index = links[index - 1].parent
            if index in rooted:
                rooted.update(path)
            else:
                node = link_maps[link.index - 1].get("parent", link_nodes[link.index - 1])
                self.error(node, f"link {link.index}: parent chain makes a cycle through link {index}; "
                           "expected links to form a tree rooted at the base")

    def point_springs(self, node, links) -> list[PointSpring]:
        if node is None:
            return []
        springs = []
        names = [link.name for link in links]
        for i, item in enumerate(self.sequence(node, "springs"), 1):
            what = f"spring {i}"
            fields = self.mapping(item, POINT_SPRING_KEYS, what)
            missing = [key for key in ("link", "k") if key not in fields]
            if missing:
                self.error(item, f"{what}: missing {', '.join(repr(m) for m in missing)}")
                continue
            link_name = self.word(fields["link"], f"{what} link", "a link's name")
            if link_name is None:
                continue
            if link_name not in names:
                self.error(fields["link"], f"{what}: link {link_name!r} is not a link{_suggest(str(link_name), names)}; "
                           "expected one of " + ", ".join(names))
                continue
            zero = (sympy.Integer(0),) * 3
            point = self.vector(fields["point"], f"{what} point") if "point" in fields else zero
            anchor = self.vector(fields["anchor"], f"{what} anchor") if "anchor" in fields else zero
            k = self.expression(fields["k"], f"{what} k")
            if point is None or anchor is None or k is None:
                continue
            name = self.text(fields.get("name"), "name") or f"spring{i}"
            if any(spring.name == name for spring in springs):
                self.error(fields.get("name", item), f"{what}: name '{name}' is already used by another spring; "
                           "expected unique spring names (they name the terms of the equations)")
                continue
            springs.append(PointSpring(name, names.index(link_name) + 1, point, anchor, k))
        return springs

    def configurations(self, node, coordinates, links, values) -> dict:
        if node is None:
            return {}
        result = {}
        names = [c.name for c in coordinates]
        for key, value_node in self.mapping(node, None, "configurations").items():
            what = f"configuration '{key}'"
            if isinstance(value_node, yaml.MappingNode):
                fields = self.mapping(value_node, names, what)
                missing = [n for n in names if n not in fields]
                if missing:
                    self.error(value_node, f"{what} gives no value for {', '.join(missing)}; expected all of "
                               + ", ".join(names))
                    continue
                items = [fields[n] for n in names]
            else:
                items = self.sequence(value_node, f"configurations.{key}")
                if len(items) != len(coordinates):
                    self.error(value_node, f"{what} has {len(items)} values; expected {len(coordinates)} "
                               f"({', '.join(names)})")
                    continue
            exprs = [self.expression(item, f"{what} {n}") for item, n in zip(items, names)]
            if any(e is None for e in exprs):
                continue
            result[key] = tuple(exprs)
            problem = _non_finite(self.path, self.located, {**values, **dict(zip(coordinates, exprs))},
                                  f"in configuration '{key}'")
            if problem is not None:
                self.errors.append(problem)
            if len(links) == len(coordinates):
                self.check_within_limits(value_node, what, exprs, links, values)
        return result

    def check_within_limits(self, node, what, exprs, links, values) -> None:
        for value, link in zip(exprs, links):
            if link.limits is None:
                continue
            number = _numeric(value, values)
            lo, hi = (_numeric(v, values) for v in link.limits)
            if None not in (number, lo, hi) and not lo - 1e-12 <= number <= hi + 1e-12:
                self.warn(node, f"{what}: link {link.index} value {number:g} is outside its limits [{lo:g}, {hi:g}]")


def check_finite(spec: RobotSpec, values: Mapping, where: str) -> None:
    """Raise a SpecError at the first of the spec's expressions that ``values`` make non-finite.

    ``values`` maps symbols to numbers (parameters, and coordinates for a
    configuration); ``where`` says what put them in ("with --at q1=0") and
    ends the message. Every located expression is evaluated by
    :func:`~robotspec.spec.expr.numeric_value` (bounded float work, no
    symbolic substitution), so ``theta: q1/q2`` at q2 = 0 or ``a: 1/(l - 1)``
    with ``--set l=1`` is reported at its file, line and column.
    """
    problem = _non_finite(spec.path, spec.expressions, values, where)
    if problem is not None:
        raise SpecError([problem])


def _non_finite(path, expressions, values, where) -> Diagnostic | None:
    for located in expressions:
        try:
            numeric_value(located.expr, values)
        except ExpressionError as exc:
            position = located.position
            return Diagnostic(path, position.line, position.col, f"{located.what}: '{_clip(located.text, 60)}' is not "
                              f"a finite real value {where}: {exc}")
    return None


# ----------------------------------------------------------------------------
# helpers


def _has_dh_link(node) -> bool:
    """Some link in the ``links`` node is written as a DH row (no origin, axis or value)."""
    if not isinstance(node, yaml.SequenceNode):
        return True
    for item in node.value:
        keys = {_scalar_value(k) for k, _ in item.value} if isinstance(item, yaml.MappingNode) else set()
        if not keys & {"origin", "axis", "value"}:
            return True
    return False


def _unit_axis(vector) -> tuple | None:
    """``vector`` divided by its length, entries exact when written exactly; None when it is zero."""
    vector = [sympy.Integer(int(x)) if isinstance(x, sympy.Float) and x == int(x) else x for x in vector]
    square = sympy.expand(sum(x * x for x in vector))
    if square == 0 or (square.is_number and float(square) < 1e-24):
        return None
    if square == 1:
        return tuple(vector)
    length = sympy.sqrt(square)
    return tuple(x / length for x in vector)


def _mark(node) -> tuple[int, int]:
    if node is None or not hasattr(node, "start_mark"):
        return 1, 1
    return node.start_mark.line + 1, node.start_mark.column + 1


def _is_plain(node) -> bool:
    """A plain (unquoted, one-line) scalar: the expression's column maps to the file's."""
    return isinstance(node, yaml.ScalarNode) and node.style is None and node.start_mark.line == node.end_mark.line


def _kind(node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    if isinstance(node, yaml.ScalarNode):
        value = _scalar_value(node)
        return "empty" if value is None else f"the {type(value).__name__} {value!r}"
    return "missing"


def _suggest(word: str, choices) -> str:
    close = difflib.get_close_matches(word, list(choices), n=3)
    if not close:
        return ""
    return " (did you mean " + " or ".join(f"'{c}'" for c in close) + "?)"


def _stem(path: str) -> str:
    base = path.replace("\\", "/").rsplit("/", 1)[-1]
    return base.rsplit(".", 1)[0] if "." in base else base


def _numeric(value, values) -> float | None:
    """float(value) after substituting parameter values, or None while symbolic."""
    if value is None:
        return None
    result = value.subs(values) if values and value.free_symbols else value
    if not result.is_number:
        return None
    try:
        return float(result)
    except TypeError:
        return None


def _numeric_matrix(matrix, values):
    entries = [_numeric(e, values) for e in matrix]
    if any(e is None for e in entries):
        return None
    return np.array(entries, dtype=float).reshape(3, 3)


class _YAMLReader(yaml.SafeLoader):
    """PyYAML's safe loader with nesting bounded and no implicit dates.

    The composer is recursive, so 3,000 nested ``[`` would exhaust Python's
    stack; nesting deeper than MAX_NESTING is a YAMLError at the node that goes
    too deep. ``2001-12-14`` stays text (a spec has no dates, and ``2001-13-45``
    would fail to construct), and ``=`` is text too.
    """

    yaml_implicit_resolvers = {
        first: [(tag, regexp) for tag, regexp in resolvers if tag not in (_YAML + "timestamp", _YAML + "value")]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        self._depth += 1
        try:
            if self._depth > MAX_NESTING:
                raise yaml.composer.ComposerError(None, None, f"nested more than {MAX_NESTING} levels deep; "
                                                  "expected a spec's few levels of lists and mappings",
                                                  self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


_SAFE_CONSTRUCTOR = yaml.constructor.SafeConstructor()
_TAG_EXPECTS = {_YAML + "null": "null or ~", _YAML + "bool": "true or false", _YAML + "int": "an integer",
                _YAML + "float": "a number", _YAML + "str": "text"}


def _scalar_value(node):
    """The Python value of a scalar node under YAML's safe schema (None for others).

    Calls the tag's constructor directly: SafeConstructor.construct_object
    would keep every node it has seen.
    """
    if not isinstance(node, yaml.ScalarNode):
        return None
    return _SAFE_CONSTRUCTOR.yaml_constructors[node.tag](_SAFE_CONSTRUCTOR, node)


def _quote(node) -> str:
    """A scalar as the user wrote it, quoted, for a message; or what kind of node it is."""
    if isinstance(node, yaml.ScalarNode):
        return f"'{_clip(node.value)}'"
    return _kind(node)


def _clip(text: str, size: int = 40) -> str:
    return text if len(text) <= size else text[:size - 3] + "..."
