"""YAML nodes: the bounded YAML reader, scalars, marks, and the node readers every part of the loader uses.

PyYAML composes the node tree (its safe loader: no tags that construct
objects); :class:`NodeReader` reads values from nodes, each error and warning a
:class:`~robotspec.spec.errors.Diagnostic` at its node's line and column.
"""

from __future__ import annotations

import difflib
import re

import numpy as np
import sympy
import yaml

from robotspec.spec.errors import Diagnostic, Location, SpecError
from robotspec.spec.expr import SPEC_MAX_TERMS, ExpressionError, numeric_value, parse_expression, unsmooth_part
from robotspec.spec.model import LocatedExpression

MAX_NESTING = 32
"""Lists and mappings nested deeper than this are refused while the YAML is read (specs need 6)."""
MAX_ERRORS = 50
"""The loader stops after this many errors (each may search the names for a suggestion)."""
YAML_TAG = "tag:yaml.org,2002:"
YAML_DECIMAL = re.compile(r"[-+]?(?:0|[1-9][0-9]*|[0-9]+\.[0-9]*(?:[eE][-+]?[0-9]+)?|\.[0-9]+(?:[eE][-+]?[0-9]+)?"
                          r"|\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))")  # YAML's numbers, decimal ones only
SCALAR_TAGS = frozenset(YAML_TAG + t for t in ("null", "bool", "int", "float", "str"))
COLLECTION_TAGS = frozenset(YAML_TAG + t for t in ("seq", "map"))


class NodeReader:
    """Diagnostics and the generic readers of YAML nodes, over the state every reader of a spec shares:
    the names declared so far (parameters, coordinates), the parameters' values, the located
    expressions (checked again once values are known) and the nodes names were declared at."""

    def __init__(self, path: str):
        self.path = path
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
        line, col = mark(node)
        return Diagnostic(self.path, line, col + col_offset, message, severity)

    def fail(self) -> None:
        if self.errors:
            errors = sorted(set(self.errors), key=lambda d: (d.line, d.col, d.message))
            if len(self.errors) >= MAX_ERRORS:
                last = max(self.errors, key=lambda d: (d.line, d.col))
                errors.append(Diagnostic(self.path, last.line, last.col, f"stopping after {MAX_ERRORS} errors"))
            raise SpecError(errors)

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
            if node.tag == YAML_TAG + "merge":
                self.error(node, "merge keys (<<) are not supported; write the keys out")
            elif node.tag not in allowed:
                tag = "!!" + node.tag[len(YAML_TAG):] if node.tag.startswith(YAML_TAG) else node.tag
                self.error(node, f"tag '{tag}' is not supported; expected plain YAML values (text, numbers, "
                           "true/false, null, lists, mappings)")
            elif isinstance(node, yaml.ScalarNode):
                node.value = joined_surrogates(node.value)
                lone = SURROGATE.search(node.value)
                if lone is not None:
                    self.error(node, f"the escape \\u{ord(lone.group()):04x} is half of a UTF-16 surrogate pair, "
                               "not a character; expected the character itself or its \\U escape")
                    continue
                try:
                    scalar_value(node)
                except Exception:  # noqa: BLE001 - any failure of YAML's constructors is the spec's error
                    self.error(node, f"'{clip(node.value)}' is not a valid !!{node.tag[len(YAML_TAG):]}; expected "
                               + TAG_EXPECTS[node.tag])
                else:
                    if node.tag in (YAML_TAG + "int", YAML_TAG + "float") and not YAML_DECIMAL.fullmatch(node.value.strip()):
                        self.error(node, f"'{clip(node.value)}' is not a decimal number; numbers are written in "
                                   "decimal (16, 0.5, 1e-3), not as 0x10, 0b1, 010, 1_000 or 1:30")
            if isinstance(node, yaml.MappingNode):
                stack.extend(item for pair in node.value for item in pair)
            elif isinstance(node, yaml.SequenceNode):
                stack.extend(node.value)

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
                self.error(key_node, f"{what}: key {kind(key_node)} is not a name; expected {expected}")
            elif key in result:
                self.error(key_node, f"{what}: key '{key}' appears twice")
            elif allowed is not None and key not in allowed:
                self.error(key_node, f"{what}: unknown key '{key}'{suggest(key, allowed)}; expected one of "
                           + ", ".join(allowed))
            else:
                result[key] = value_node
        return result

    def not_mapping(self, node, what) -> dict:
        self.error(node, f"{what} is {kind(node)}; expected a mapping")
        return {}

    def sequence(self, node, what) -> list:
        if not isinstance(node, yaml.SequenceNode):
            self.error(node, f"'{what}' is {kind(node)}; expected a list")
            return []
        return list(node.value)

    def scalar(self, node):
        return scalar_value(node)

    def word(self, node, what, expected) -> str | None:
        """A name written as a scalar (a link's name, a joint type), as text; None with an error otherwise."""
        value = self.scalar(node)
        if value is None or isinstance(value, bool) or not isinstance(value, (str, int, float)):
            self.error(node, f"{what} is {kind(node)}; expected {expected}")
            return None
        return str(value)

    def text(self, node, what) -> str | None:
        if node is None:
            return None
        value = self.scalar(node)
        if not isinstance(value, (str, int, float)) or isinstance(value, bool):
            self.error(node, f"'{what}' is {kind(node)}; expected text")
            return None
        return str(value)

    def expression(self, node, what, names=None, constant=True) -> sympy.Expr | None:
        """A safe expression from a scalar node, or None (error recorded).

        A ``constant`` (everything but a DH row's a, alpha, d, theta) may not
        depend on the coordinates.
        """
        if not isinstance(node, yaml.ScalarNode):
            self.error(node, f"{what} is {kind(node)}; expected an expression")
            return None
        value = self.scalar(node)
        if value is None:
            self.error(node, f"{what} is empty; expected an expression")
            return None
        try:
            result = parse_expression(value, self.names if names is None else names, SPEC_MAX_TERMS)
        except ExpressionError as exc:
            self.error(node, f"{what}: {exc}", exc.col if is_plain(node) else 0)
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
                self.error(node, f"{what}: '{clip(str(value), 60)}' is not a finite real value with the parameters' "
                           f"values: {exc}")
                return None
            line, col = mark(node)
            self.located.append(LocatedExpression(what, str(value), result, Location(line, col)))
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



SURROGATE = re.compile("[\ud800-\udfff]")
SURROGATE_PAIR = re.compile("[\ud800-\udbff][\udc00-\udfff]")


def joined_surrogates(text: str) -> str:
    """``text`` with each UTF-16 surrogate pair (YAML's ``"\\ud83e\\udd16"``, as JSON writes a character
    beyond U+FFFF) joined into its character, as JSON reads it; a lone surrogate stays."""
    if not SURROGATE.search(text):
        return text
    return SURROGATE_PAIR.sub(lambda m: m.group().encode("utf-16-le", "surrogatepass").decode("utf-16-le"), text)


def mark(node) -> tuple[int, int]:
    if node is None or not hasattr(node, "start_mark"):
        return 1, 1
    return node.start_mark.line + 1, node.start_mark.column + 1


def is_plain(node) -> bool:
    """A plain (unquoted, one-line) scalar: the expression's column maps to the file's."""
    return isinstance(node, yaml.ScalarNode) and not node.style and node.start_mark.line == node.end_mark.line


def kind(node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    if isinstance(node, yaml.ScalarNode):
        value = scalar_value(node)
        return "empty" if value is None else f"the {type(value).__name__} {value!r}"
    return "missing"


def suggest(word: str, choices) -> str:
    close = difflib.get_close_matches(word, list(choices), n=3)
    if not close:
        return ""
    return " (did you mean " + " or ".join(f"'{c}'" for c in close) + "?)"


def stem(path: str) -> str:
    base = path.replace("\\", "/").rsplit("/", 1)[-1]
    return base.rsplit(".", 1)[0] if "." in base else base


def known_number(value, values) -> float | None:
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


def known_matrix(matrix, values):
    entries = [known_number(e, values) for e in matrix]
    if any(e is None for e in entries):
        return None
    return np.array(entries, dtype=float).reshape(3, 3)


class BoundedYAMLReader(yaml.SafeLoader):
    """PyYAML's safe loader with nesting bounded and no implicit dates.

    The composer is recursive, so 3,000 nested ``[`` would exhaust Python's
    stack; nesting deeper than MAX_NESTING is a YAMLError at the node that goes
    too deep. ``2001-12-14`` stays text (a spec has no dates, and ``2001-13-45``
    would fail to construct), and ``=`` is text too.
    """

    yaml_implicit_resolvers = {
        first: [(tag, regexp) for tag, regexp in resolvers if tag not in (YAML_TAG + "timestamp", YAML_TAG + "value")]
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


class GeneratedYAMLReader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """libyaml's composer (PyYAML's where libyaml is absent) with BoundedYAMLReader's resolvers, for the
    spec text robotspec writes from a URDF (its nesting is robotspec's: no bound needed)."""

    yaml_implicit_resolvers = BoundedYAMLReader.yaml_implicit_resolvers


SAFE_CONSTRUCTOR = yaml.constructor.SafeConstructor()
TAG_EXPECTS = {YAML_TAG + "null": "null or ~", YAML_TAG + "bool": "true or false", YAML_TAG + "int": "an integer",
                YAML_TAG + "float": "a number", YAML_TAG + "str": "text"}


def scalar_value(node):
    """The Python value of a scalar node under YAML's safe schema (None for others).

    Calls the tag's constructor directly: SafeConstructor.construct_object
    would keep every node it has seen.
    """
    if not isinstance(node, yaml.ScalarNode):
        return None
    return SAFE_CONSTRUCTOR.yaml_constructors[node.tag](SAFE_CONSTRUCTOR, node)

def quoted(node) -> str:
    """A scalar as the user wrote it, quoted, for a message; or what kind of node it is."""
    if isinstance(node, yaml.ScalarNode):
        return f"'{clip(node.value)}'"
    return kind(node)


def clip(text: str, size: int = 40) -> str:
    return text if len(text) <= size else text[:size - 3] + "..."
