"""The spec's ``links``: DH rows and general joints, their bodies (mass, com, inertia), limits, springs,
motors, friction, and the tree they make (docs/spec-format.md)."""

from __future__ import annotations

import difflib
import math

import numpy as np
import sympy
import yaml

from robotspec.spec.decimals import quarter_turns
from robotspec.spec.errors import Location
from robotspec.spec.model import Friction, JointSpring, Link, Motor
from robotspec.spec.transforms import rotation_transform, rpy_transform
from robotspec.spec.yaml_nodes import NodeReader, kind, known_matrix, known_number, mark, suggest

JOINT_TYPES = {"revolute": "revolute", "R": "revolute", "prismatic": "prismatic", "P": "prismatic"}
INERTIA_KEYS = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
TRANSFORM_KEYS = ("xyz", "rpy")
ORIGIN_KEYS = ("xyz", "rpy", "rotation")
DH_KEYS = ("a", "alpha", "d", "theta")
JOINT_SPRING_KEYS = ("k", "rest")
MOTOR_KEYS = ("inertia", "gear_ratio")
FRICTION_KEYS = ("viscous", "coulomb", "offset", "smooth")

ANGLE_SNAP_TOLERANCE = 1e-6
RPY_SNAP_TOLERANCE = 1e-9  # a general joint's rpy decimal this close to a multiple of pi/2 is taken as it


class LinkReader(NodeReader):
    """Reads the ``links`` section (and ``base``/``tool`` transforms) of a spec."""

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
            numeric = known_number(mass, values)
            if numeric is not None and numeric < 0:
                self.error(fields["mass"], f"{what}: mass is negative ({numeric:g}); expected a mass >= 0")
        com = self.vector(fields["com"], f"{what} com") if "com" in fields else (sympy.Integer(0),) * 3
        inertia = self.inertia(fields.get("inertia"), what, values)
        limits = self.limits(fields.get("limits"), what, values)
        mass_bounds = self.limits(fields.get("mass_bounds"), what, values, "mass_bounds")
        if mass_bounds is not None and (known_number(mass_bounds[0], values) or 0) < 0:
            self.error(fields["mass_bounds"], f"{what}: mass_bounds start below 0; expected [lo, hi] with 0 <= lo <= hi")
        com_box = self.box(fields.get("com_box"), what, values)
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
                self.error(fields["parent"], f"{what}: parent {wanted!r} is not a link{suggest(str(wanted), list(names))}; "
                           "expected 'base' or one of " + ", ".join(names))
        spring = self.joint_spring(fields.get("spring"), what)
        damping = self.expression(fields["damping"], f"{what} damping") if "damping" in fields else None
        motor = self.motor(fields.get("motor"), what)
        friction = self.friction(fields.get("friction"), what, values)
        line, col = mark(node)
        origin, axis, value, moving_origin = general if general is not None else (None, None, None, None)
        return Link(index=i, name=name, joint=joint or "revolute",
                    parent=parent, a=row["a"], alpha=row["alpha"], d=row["d"], theta=row["theta"], mass=mass,
                    com=com, inertia=inertia, limits=limits, spring=spring, damping=damping, motor=motor,
                    position=Location(line, col), friction=friction, origin=origin, axis=axis, value=value,
                    velocity_limit=velocity_limit, effort_limit=effort_limit, moving_origin=moving_origin,
                    mass_bounds=mass_bounds, com_box=com_box)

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
                axis = unit_axis(vector)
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
            nearest, distance = quarter_turns(float(atom))
            if distance <= RPY_SNAP_TOLERANCE:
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
        numeric = known_matrix(matrix, {}) if not matrix.free_symbols else None
        if numeric is not None and (np.max(np.abs(numeric @ numeric.T - np.eye(3))) > 1e-9
                                    or abs(np.linalg.det(numeric) - 1) > 1e-9):
            self.error(node, f"{what} is not a rotation (R R^T = I and det R = 1 within 1e-9)")
            return None
        return matrix

    def check_angle(self, node, value, what) -> None:
        """Warn when a float in an angle is within 1e-6 of a multiple of pi/2."""
        for atom in value.atoms(sympy.Float):
            nearest, distance = quarter_turns(float(atom))
            if float(atom) != 0 and distance <= ANGLE_SNAP_TOLERANCE:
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
            self.error(node, f"{what}: inertia is {kind(node)}; expected a 3x3 matrix or {{ixx, iyy, izz, ...}}")
            return sympy.ImmutableMatrix.zeros(3, 3)
        numeric = known_matrix(matrix, values)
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

    def limits(self, node, what, values, key="limits"):
        if node is None:
            return None
        pair = self.vector(node, f"{what} {key}", size=2)
        if pair is None:
            return None
        lo, hi = (known_number(v, values) for v in pair)
        if lo is not None and hi is not None and lo > hi:
            self.error(node, f"{what}: {key} [{lo:g}, {hi:g}] have lo > hi; expected [lo, hi] with lo <= hi")
        return pair

    def box(self, node, what, values):
        """``com_box: [[x_lo, y_lo, z_lo], [x_hi, y_hi, z_hi]]`` in the link's frame, or None."""
        if node is None:
            return None
        corners = self.sequence(node, f"{what} com_box")
        if len(corners) != 2:
            if isinstance(node, yaml.SequenceNode):
                self.error(node, f"{what}: com_box has {len(corners)} entries; expected [[x_lo, y_lo, z_lo], "
                           "[x_hi, y_hi, z_hi]]")
            return None
        lo, hi = (self.vector(corner, f"{what} com_box[{k}]") for k, corner in enumerate(corners))
        if lo is None or hi is None:
            return None
        for axis, (a, b) in enumerate(zip(lo, hi)):
            a, b = known_number(a, values), known_number(b, values)
            if a is not None and b is not None and a > b:
                self.error(node, f"{what}: com_box's {'xyz'[axis]} range [{a:g}, {b:g}] has lo > hi")
        return lo, hi

    def rate_limit(self, node, what, key, values):
        """A ``velocity_limit`` (|qd| bound, rad/s or m/s) or ``effort_limit`` (|tau| bound, N m or N):
        a constant expression, >= 0 once its parameters have values; None when absent."""
        if node is None:
            return None
        bound = self.expression(node, f"{what} {key}")
        number = known_number(bound, values)
        if number is not None and not 0 <= number < math.inf:
            self.error(node, f"{what}: {key} is {number:g}; expected a finite bound >= 0")
        return bound

    def joint_spring(self, node, what):
        """``spring: {k, rest}``: the stiffness k (required) and the rest value (default 0)."""
        found = self.required_and_default(node, f"{what} spring", JOINT_SPRING_KEYS, "stiffness", 0)
        return JointSpring(*found) if found is not None else None

    def motor(self, node, what):
        """``motor: {inertia, gear_ratio}``: the rotor inertia Jm (required) and the ratio (default 1)."""
        found = self.required_and_default(node, f"{what} motor", MOTOR_KEYS, "rotor inertia Jm", 1)
        return Motor(*found) if found is not None else None

    def required_and_default(self, node, what, keys, meaning, default):
        """The two expressions of a section of ``keys`` = (required, optional): the first's absence is
        an error naming ``meaning``, the second defaults to ``default``; None where either fails."""
        if node is None:
            return None
        required, optional = keys
        fields = self.mapping(node, keys, what)
        if required not in fields:
            self.error(node, f"{what}: missing '{required}' ({meaning})")
            return None
        first = self.expression(fields[required], f"{what} {required}")
        second = self.expression(fields[optional], f"{what} {optional}") if optional in fields \
            else sympy.Integer(default)
        return (first, second) if first is not None and second is not None else None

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
            number = known_number(entries["smooth"], values)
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



def unit_axis(vector) -> tuple | None:
    """``vector`` divided by its length, entries exact when written exactly; None when it is zero."""
    vector = [sympy.Integer(int(x)) if isinstance(x, sympy.Float) and x == int(x) else x for x in vector]
    square = sympy.expand(sum(x * x for x in vector))
    if square == 0 or (square.is_number and float(square) < 1e-24):
        return None
    if square == 1:
        return tuple(vector)
    length = sympy.sqrt(square)
    return tuple(x / length for x in vector)
