"""The spec's ``parameters``, ``coordinates``, ``springs`` and ``configurations``, the checks on the
names they declare, and the finite-value check of every located expression once values are known."""

from __future__ import annotations

import re
from collections.abc import Mapping

import sympy
import yaml

from robotspec.spec.errors import Diagnostic, SpecError
from robotspec.spec.expr import ExpressionError, name_problem, numeric_value
from robotspec.spec.model import Parameter, PointSpring, RobotSpec, limited_variable
from robotspec.spec.yaml_nodes import NodeReader, clip, known_number, quoted, suggest

POINT_SPRING_KEYS = ("name", "link", "point", "anchor", "k")


class SectionReader(NodeReader):
    """Reads the sections of a spec around its links."""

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
                    self.error(item, f"coordinate {quoted(item)} {problem}")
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
                self.error(variable_node, f"link {i}: variable {quoted(variable_node)} {problem}")
                continue
            if name in self.names:
                self.error(variable_node if variable_node is not None else link.get("joint"),
                           f"link {i}: variable '{name}' is already declared (as a parameter or another joint's variable)")
                continue
            symbol = sympy.Symbol(name, real=True)
            self.names[name] = symbol
            symbols.append(symbol)
        return symbols, False

    def gravity_magnitude(self) -> sympy.Expr:
        """The default gravity's g: the parameter g (declared, or 9.81 added), or the number 9.81 when g
        names a coordinate (which is a joint's value, not gravity)."""
        g = self.names["g"]
        return sympy.Float(9.81) if g in self.coordinate_set else g

    def check_output_names(self, coordinates, link_maps) -> None:
        """No name may read like a symbol of the output: ``c1``/``s23`` (cos q1, sin(q2 + q3) abbreviated)
        or ``q1_dot``/``q1_ddot`` (the velocities and accelerations of the equations of motion); and no
        coordinate may be named like a column of the samples identify reads and excite writes: ``t`` (the
        time) or ``tau_q1`` (q1's torque)."""
        derived = {f"{c}{suffix}": (c, word) for c in coordinates
                   for suffix, word in (("_dot", "velocity"), ("_ddot", "acceleration"))}
        columns = {c.name: "the samples' time column" for c in coordinates if c.name == "t"}
        columns.update({f"tau_{c}": f"the samples' torque column of {c}" for c in coordinates
                        if f"tau_{c}" in {q.name for q in coordinates}})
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
            elif name in columns and symbol in set(coordinates):
                self.error(node, f"coordinate '{name}' is named like {columns[name]} of identify and excite; "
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
                self.error(fields["link"], f"{what}: link {link_name!r} is not a link{suggest(str(link_name), names)}; "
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
            problem = non_finite(self.path, self.located, {**values, **dict(zip(coordinates, exprs))},
                                  f"in configuration '{key}'")
            if problem is not None:
                self.errors.append(problem)
            self.check_within_limits(value_node, what, dict(zip(coordinates, exprs)), coordinates, links, values)
        return result

    def check_within_limits(self, node, what, configuration, coordinates, links, values) -> None:
        """Warn for each link whose joint variable (:func:`~robotspec.spec.model.limited_variable`: its
        coordinate, or the joint value of a coupled joint) is outside its ``limits`` at ``configuration``."""
        for link in links:
            if link.limits is None:
                continue
            number = known_number(limited_variable(link, coordinates).xreplace(configuration), values)
            lo, hi = (known_number(v, values) for v in link.limits)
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
    problem = non_finite(spec.path, spec.expressions, values, where)
    if problem is not None:
        raise SpecError([problem])


def non_finite(path, expressions, values, where) -> Diagnostic | None:
    for located in expressions:
        try:
            numeric_value(located.expr, values)
        except ExpressionError as exc:
            position = located.position
            return Diagnostic(path, position.line, position.col, f"{located.what}: '{clip(located.text, 60)}' is not "
                              f"a finite real value {where}: {exc}")
    return None
