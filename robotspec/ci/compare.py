"""Semantic diff of derived equations, for CI (``robotspec diff`` and ``check``).

A derived JSON document is flattened into named entries (``H_0^3[0,3]``,
``D[1,2]``, ``c_221``, ``g[1]``); two documents are compared entry by entry.
Entries written differently but algebraically equal count as unchanged: proved
exactly when the difference is a rational function of sines, cosines and
symbols of at most EXACT_OPS_LIMIT operations (robotspec.algebra.trig.is_zero:
the canonical form modulo cos^2 + sin^2 = 1, so sin(q)**2 + cos(q)**2 - 1 and
cos(q1 + q2) - (c1 c2 - s1 s2) are proved zero), otherwise by evaluation at
seeded random points; the result says which. Metadata (versions, the spec's
hash and path) is not compared.
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
import math
import os
import re
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import sympy

from robotspec.algebra.trig import is_zero
from robotspec.spec.errors import RobotspecError
from robotspec.spec.expr import RESERVED, ExpressionError, parse_expression

METADATA_KEYS = frozenset({"robotspec", "version", "command", "derived_from"})
ONE_BASED_COMMANDS = frozenset({"dynamics"})
EXACT_OPS_LIMIT = 300       # larger differences are checked numerically
NUMERIC_POINTS = 6
RELATIVE_TOLERANCE = 1e-9
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z_0-9]*")


@dataclass(frozen=True)
class Change:
    """One entry that differs: ``old`` or ``new`` is None when added or removed."""

    file: str
    name: str
    old: object
    new: object


@dataclass(frozen=True)
class DiffResult:
    """Everything ``robotspec diff`` reports."""

    old: str
    new: str
    changed: tuple[Change, ...]
    added: tuple[Change, ...]
    removed: tuple[Change, ...]
    unchanged: Mapping[str, int] = field(default_factory=dict)

    @property
    def same(self) -> bool:
        return not (self.changed or self.added or self.removed)


# ----------------------------------------------------------------------------
# reading and flattening


MAX_DEPTH = 64             # nesting of a derived document (robotspec writes at most 6 levels)
_SURROGATE = re.compile("[\ud800-\udfff]")
_JSON_TYPES = {dict: "an object", list: "an array", str: "a string", bool: "a boolean", int: "an integer",
               float: "a number", type(None): "null"}


def read_document(path: str) -> dict:
    """A robotspec-derived JSON document, or a RobotspecError naming what is wrong and where
    (``FILE:LINE:COL`` for JSON syntax, ``FILE: at KEY[INDEX]...`` for a value of the wrong shape)."""
    try:
        with open(path, encoding="utf-8") as handle:
            text = handle.read()
    except OSError as exc:
        raise RobotspecError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise RobotspecError(f"{path}: not UTF-8 text (byte {exc.start}); expected a robotspec JSON file") from None
    try:
        document = json.loads(text)
    except json.JSONDecodeError as exc:
        raise RobotspecError(f"{path}:{exc.lineno}:{exc.colno}: not valid JSON: {exc.msg}") from None
    except ValueError:  # an integer longer than Python's int-max-str-digits
        raise RobotspecError(f"{path}: not a robotspec result: an integer of more than "
                             f"{sys.get_int_max_str_digits()} digits") from None
    except RecursionError:
        raise RobotspecError(f"{path}: not a robotspec result: nested too deeply") from None
    if not isinstance(document, dict) or document.get("robotspec") != 1 or not isinstance(document.get("command"), str):
        raise RobotspecError(f"{path}: not a robotspec result; expected a JSON object with \"robotspec\": 1 "
                             "and \"command\" (from robotspec derive or --format json)")
    problem = None if _plain(text, document) else shape_problem(document)
    if problem is None:
        problem = layout_problem(document)
    if problem is not None:
        raise RobotspecError(f"{path}: not a robotspec result: {problem}")
    return document


def _where(steps: tuple) -> str:
    if len(steps) > 8:
        return _where(steps[:4]) + "..." + _where(steps[-2:])
    text = "".join(f"[{step}]" if isinstance(step, int) else f".{step}" for step in steps).lstrip(".")
    return text or "the top level"


def _kind(value) -> str:
    return _JSON_TYPES.get(type(value), type(value).__name__)


_STRING = re.compile(r'"(?:[^"\\]|\\.)*"')


_SURROGATE_ESCAPE = re.compile(r"\\u[dD][89a-fA-F]")


def _plain(text: str, document) -> bool:
    """True when ``document`` (parsed from ``text``) nests at most MAX_DEPTH deep and holds no lone
    surrogate: both found at C speed (the nesting from the brackets outside strings; a surrogate only
    from a ``\\uD800``-``\\uDFFF`` escape, the UTF-8 text itself cannot hold one, and then by encoding),
    so :func:`shape_problem`'s walk runs only to locate a problem."""
    if _SURROGATE_ESCAPE.search(text):
        try:
            json.dumps(document, ensure_ascii=False).encode("utf-8")
        except UnicodeEncodeError:
            return False
    brackets = np.frombuffer(_STRING.sub("", text).encode("ascii", "ignore"), dtype=np.uint8)
    steps = (brackets == ord("[")).astype(np.int32) + (brackets == ord("{")) - (brackets == ord("]")) - (brackets == ord("}"))
    return steps.size == 0 or int(np.cumsum(steps).max()) <= MAX_DEPTH + 1


def shape_problem(document: Mapping) -> str | None:
    """The first string (keys too) that is not text (a lone surrogate, which no file encoding can
    hold) or value nested deeper than MAX_DEPTH, located by its JSON path; None if there is none.
    Iterative, linear in the document's size."""
    stack: list[tuple[tuple, object]] = [((), document)]
    while stack:
        steps, value = stack.pop()
        if len(steps) > MAX_DEPTH:
            return f"at {_where(steps[:MAX_DEPTH])}: nested deeper than {MAX_DEPTH} levels"
        if isinstance(value, str) and _SURROGATE.search(value):
            return f"at {_where(steps)}: a string with a lone surrogate (\\u{ord(_SURROGATE.search(value)[0]):04x}), not text"
        if isinstance(value, dict):
            for key, item in value.items():
                if _SURROGATE.search(key):
                    return f"at {_where(steps)}: a key with a lone surrogate, not text"
                stack.append(((*steps, key), item))
        elif isinstance(value, list):
            stack.extend(((*steps, i), item) for i, item in enumerate(value))
    return None


def layout_problem(document: Mapping) -> str | None:
    """The part :func:`flatten` reads by its shape that has another one, located, or None:
    fk's ``end_effector`` must be an object (``position``, ``rotation`` arrays) and dynamics'
    ``christoffel`` a list of ``{"i", "j", "k", "value"}`` objects with integer indices."""
    if document.get("command") == "fk" and "end_effector" in document:
        end = document["end_effector"]
        if not isinstance(end, dict):
            return f"at end_effector: expected an object (name, position, rotation), got {_kind(end)}"
        for key in ("position", "rotation"):
            if key in end and not isinstance(end[key], list):
                return f"at end_effector.{key}: expected an array, got {_kind(end[key])}"
    if "christoffel" in document:
        symbols = document["christoffel"]
        if not isinstance(symbols, list):
            return f"at christoffel: expected an array of {{i, j, k, value}} objects, got {_kind(symbols)}"
        for n, item in enumerate(symbols):
            if not isinstance(item, dict):
                return f"at christoffel[{n}]: expected an object with i, j, k and value, got {_kind(item)}"
            missing = [key for key in ("i", "j", "k", "value") if key not in item]
            if missing:
                return f"at christoffel[{n}]: expected an object with i, j, k and value; {', '.join(missing)} missing"
            for key in ("i", "j", "k"):
                if type(item[key]) is not int or not 0 <= item[key] < 10**6:
                    return f"at christoffel[{n}].{key}: expected an index (an integer >= 0), got {_kind(item[key])}"
    return None


def _is_matrix(value) -> bool:
    return isinstance(value, list) and bool(value) and _LISTS.issuperset(map(type, value))


_SCALARS = frozenset({int, float, str, bool, type(None)})
_LISTS = frozenset({list})
_STRINGS = frozenset({str})
_NAMED_KEYS = frozenset({"name", "matrix"})


@functools.lru_cache(maxsize=256)
def _suffixes(rows: int, columns: int, first: int) -> tuple[str, ...]:
    """``[r,c]`` of every entry of a rows x columns matrix, row by row, indices from ``first``."""
    return tuple(f"[{r},{c}]" for r in range(first, rows + first) for c in range(first, columns + first))


def _flatten_matrix(prefix: str, value: list, one_based: bool, out: _Entries) -> None:
    """A matrix's entries ``prefix[r,c]``: a rectangular one of numbers and strings in one update
    (the names' suffixes shared by every matrix of its shape), any other entry by entry."""
    out.indexed.add(prefix.partition("[")[0])
    width = len(value[0])
    entries = list(itertools.chain.from_iterable(value))
    if len(entries) == width * len(value) and set(map(len, value)) == {width} \
            and _SCALARS.issuperset(map(type, entries)):
        out.update(zip(map(prefix.__add__, _suffixes(len(value), width, int(one_based))), entries))
        return
    for r, row in enumerate(value, int(one_based)):
        for c, entry in enumerate(row, int(one_based)):
            if isinstance(entry, (list, dict)):
                _flatten_value(f"{prefix}[{r},{c}]", entry, one_based, out)
            else:
                out[f"{prefix}[{r},{c}]"] = entry


def _flatten_uniform_named(items: list, one_based: bool, out: _Entries) -> bool:
    """fk's list of ``{"name", "matrix"}`` items all at once when every item is just those two keys, the
    names distinct strings without ``[`` and new to ``out``, and the matrices of numbers and strings of
    one rectangular shape: the entries the item-by-item loop gives, in its order, built by C-speed
    passes; False (nothing done) otherwise."""
    if not all(len(item) == 2 and "matrix" in item for item in items):
        return False
    names = [item["name"] for item in items]
    matrices = [item["matrix"] for item in items]
    if not _STRINGS.issuperset(map(type, names)) or len(set(names)) != len(names) \
            or any("[" in name for name in names) or not out.keys().isdisjoint(names) or not out.indexed.isdisjoint(names):
        return False
    if not _LISTS.issuperset(map(type, matrices)) or len(set(map(len, matrices))) != 1 or not matrices[0]:
        return False
    rows = list(itertools.chain.from_iterable(matrices))
    if not _LISTS.issuperset(map(type, rows)) or len(set(map(len, rows))) != 1 or not rows[0]:
        return False
    entries = list(itertools.chain.from_iterable(rows))
    if not _SCALARS.issuperset(map(type, entries)):
        return False
    suffixes = _suffixes(len(matrices[0]), len(rows[0]), int(one_based))
    out.update(zip([name + suffix for name in names for suffix in suffixes], entries))
    out.indexed.update(names)
    return True


def _flatten_value(prefix: str, value, one_based: bool, out: _Entries) -> None:
    if isinstance(value, dict):
        for key in sorted(value):
            _flatten_value(f"{prefix}.{key}" if prefix else key, value[key], one_based, out)
    elif _is_matrix(value):
        _flatten_matrix(prefix, value, one_based, out)
    elif isinstance(value, list) and value and all(isinstance(v, dict) and "name" in v for v in value):
        if _flatten_uniform_named(value, one_based, out):
            return
        for item in value:
            body = item.get("matrix")
            name = str(item["name"])
            if body is not None and name not in out and name.partition("[")[0] not in out.indexed:
                if _is_matrix(body):
                    _flatten_matrix(name, body, one_based, out)
                else:
                    _flatten_value(name, body, one_based, out)
            if len(item) > 1 + ("matrix" in item):
                for key in sorted(key for key in item if key not in _NAMED_KEYS):
                    _flatten_value(f"{name}.{key}", item[key], one_based, out)
    elif isinstance(value, list):
        if all(not isinstance(v, (list, dict)) for v in value) and prefix in ("coordinates", "columns", "rows"):
            out[prefix] = ", ".join(str(v) for v in value)
            return
        out.indexed.add(prefix.partition("[")[0])
        for i, entry in enumerate(value, int(one_based)):
            _flatten_value(f"{prefix}[{i}]", entry, one_based, out)
    else:
        if "[" in prefix:
            out.indexed.add(prefix.partition("[")[0])
        out[prefix] = value


class _Entries(dict):
    """Flattened entries, and ``indexed``: the entries' names up to their first '[' (the names
    matrix bodies were flattened under), so a repeated body is found in O(1), not by a scan."""

    def __init__(self):
        super().__init__()
        self.indexed: set[str] = set()


def flatten(document: Mapping) -> dict[str, object]:
    """Named entries of a derived document: ``H_0^3[0,3]``, ``P_0[0]``, ``D[1,2]``, ``c_221``."""
    command = document.get("command")
    one_based = command in ONE_BASED_COMMANDS
    out = _Entries()
    body = {k: v for k, v in document.items() if k not in METADATA_KEYS}
    if command == "fk" and "end_effector" in body:
        end = dict(body.pop("end_effector"))
        n = str(end.get("name", "H_0^n")).split("^")[-1]
        end.pop("matrix", None)
        end.pop("name", None)
        _flatten_value("P_0", end.pop("position", []), False, out)
        _flatten_value(f"R_0^{n}", end.pop("rotation", []), False, out)
        for key in sorted(end):
            _flatten_value(f"end_effector.{key}", end[key], False, out)
    if "christoffel" in body:
        for item in body.pop("christoffel"):
            out[f"c_{item['i']}{item['j']}{item['k']}"] = item["value"]
    _flatten_value("", body, one_based, out)
    return dict(out)


# ----------------------------------------------------------------------------
# equality


def _symbols_of(*texts: str) -> dict[str, sympy.Symbol]:
    names = set()
    for text in texts:
        names.update(name for name in _IDENTIFIER.findall(text) if name not in RESERVED)
    return {name: sympy.Symbol(name, real=True) for name in sorted(names)}


def _parse(text, names) -> sympy.Expr | None:
    if isinstance(text, bool):
        return None
    if isinstance(text, (int, float)):
        return sympy.Float(text) if isinstance(text, float) else sympy.Integer(text)
    if not isinstance(text, str):
        return None
    try:
        return parse_expression(text, names)
    except ExpressionError:
        return None


def _seed(name: str) -> int:
    return int.from_bytes(hashlib.sha256(name.encode()).digest()[:8], "little")


def equal_by(name: str, old, new) -> str | None:
    """How ``old`` and ``new`` were found equal ('identical', 'exact', 'numeric'), or None."""
    if old == new or _both_nan(old, new):
        return "identical"
    if _number(old) and _number(new):
        return "numeric" if _close(old, new) else None
    names = _symbols_of(*(str(v) for v in (old, new)))
    a, b = _parse(old, names), _parse(new, names)
    if a is None or b is None:
        return None
    difference = a - b
    if sympy.count_ops(difference) <= EXACT_OPS_LIMIT and _proved_zero(difference):
        return "exact"
    return "numeric" if _numerically_equal(name, a, b, names) else None


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _both_nan(old, new) -> bool:
    """NaN in both: the same entry (a NaN is not equal to itself, but a file is equal to itself)."""
    return isinstance(old, float) and isinstance(new, float) and math.isnan(old) and math.isnan(new)


def _close(old: int | float, new: int | float) -> bool:
    """|old - new| <= RELATIVE_TOLERANCE max(|old|, |new|) or <= 1e-12, in exact rationals: integers
    of any length (JSON's 4000-digit ones) are compared without converting them to float."""
    if any(isinstance(v, float) and not math.isfinite(v) for v in (old, new)):
        return old == new
    a, b = Fraction(old), Fraction(new)
    return abs(a - b) <= max(Fraction(RELATIVE_TOLERANCE) * max(abs(a), abs(b)), Fraction(1e-12))


def _proved_zero(difference: sympy.Expr) -> bool:
    """The exact trigonometric zero test; False when it does not apply (sqrt, atan2, half angles)."""
    try:
        return is_zero(difference)
    except ValueError:
        return False


def _numerically_equal(name: str, a: sympy.Expr, b: sympy.Expr, names: Mapping[str, sympy.Symbol]) -> bool:
    """Equal at NUMERIC_POINTS seeded random points (each symbol uniform in [-1.7, 1.7])."""
    rng = np.random.default_rng(_seed(name))
    symbols = list(names.values())
    for _ in range(NUMERIC_POINTS):
        point = {s: sympy.Float(v, 20) for s, v in zip(symbols, rng.uniform(-1.7, 1.7, len(symbols)))}
        try:
            x, y = complex(a.evalf(20, subs=point)), complex(b.evalf(20, subs=point))
        except (OverflowError, TypeError):  # beyond a double, or not a number at the point
            return False
        if not (math.isfinite(abs(x)) and math.isfinite(abs(y))):
            return False
        if abs(x - y) > RELATIVE_TOLERANCE * max(1.0, abs(x), abs(y)):
            return False
    return True


# ----------------------------------------------------------------------------
# documents, files, directories


_MISSING = object()


def compare_documents(old: Mapping, new: Mapping, file: str, counts: dict) -> tuple[list, list, list]:
    """(changed, added, removed) entries between two derived documents."""
    if old == new:  # equal at C speed (a NaN is not: it takes the entry-by-entry route, which finds it equal)
        counts["identical"] = counts.get("identical", 0) + len(flatten(old))
        return [], [], []
    a, b = flatten(old), flatten(new)
    changed, added, removed = [], [], []
    identical = 0
    for name, before in a.items():
        after = b.get(name, _MISSING)
        if after is _MISSING:
            removed.append(Change(file, name, before, None))
            continue
        if before == after:  # equal_by's first test, without its call for each of a large file's entries
            identical += 1
            continue
        method = equal_by(f"{file}:{name}", before, after)
        if method is None:
            changed.append(Change(file, name, before, after))
        else:
            counts[method] = counts.get(method, 0) + 1
    if identical:
        counts["identical"] = counts.get("identical", 0) + identical
    added = [Change(file, name, None, b[name]) for name in b if name not in a]
    return changed, added, removed


def _json_files(directory: str) -> dict[str, str]:
    found = {}
    for root, _, files in os.walk(directory):
        for name in files:
            if name.endswith(".json"):
                path = os.path.join(root, name)
                found[os.path.relpath(path, directory)] = path
    return dict(sorted(found.items()))


def diff_documents(pairs: list[tuple[str, dict | None, dict | None]], old: str, new: str) -> DiffResult:
    """Compare (file, old document, new document) pairs; a None side is a missing file."""
    changed, added, removed, counts = [], [], [], {}
    for file, a, b in pairs:
        if a is None:
            added += [Change(file, name, None, value) for name, value in flatten(b).items()]
        elif b is None:
            removed += [Change(file, name, value, None) for name, value in flatten(a).items()]
        else:
            c, ad, rm = compare_documents(a, b, file, counts)
            changed += c
            added += ad
            removed += rm
    return DiffResult(old, new, tuple(changed), tuple(added), tuple(removed), dict(sorted(counts.items())))


def diff_paths(old: str, new: str) -> DiffResult:
    """``robotspec diff OLD NEW`` on two derived files or two directories of them."""
    if os.path.isdir(old) != os.path.isdir(new):
        raise RobotspecError(f"cannot compare a directory with a file: {old}, {new}")
    if not os.path.isdir(old):
        return diff_documents([(os.path.basename(new), read_document(old), read_document(new))], old, new)
    a, b = _json_files(old), _json_files(new)
    pairs = [(name, read_document(a[name]) if name in a else None, read_document(b[name]) if name in b else None)
             for name in sorted(set(a) | set(b))]
    return diff_documents(pairs, old, new)
