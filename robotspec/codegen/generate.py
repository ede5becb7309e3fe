"""Generated code: a robot's fk, jacobian, M, g and tau as straight-line NumPy, C99 or Python.

:func:`code_model` gathers the outputs as one :class:`~robotspec.compile.straightline.Program`
(fk and the geometric Jacobian from robotspec.kinematics.forward, the Jacobian left as
products of the frames' entries so that it shares their subexpressions; tau, g
and M from the customized recursions of robotspec.dynamics.newton_euler; any further
``{name: sympy matrix}`` given), then :func:`~robotspec.compile.straightline.optimize`
shares common subexpressions across all of them and moves every subexpression
that depends only on the parameters into a *parameter block* (computed once per
call, whatever the batch size). Each printed function keeps only the lines its
outputs need.

Generated functions take ``q``, ``qd``, ``qdd`` (coordinate order), and
``params`` (the spec's parameters in declaration order) when the parameters
are an argument rather than baked in as numbers. Units are those of the spec's
numbers (SI): angles rad, lengths m, masses kg, inertias kg m^2; tau and g in
N m (revolute) or N (prismatic), M in kg m^2, kg m or kg.

Operation counts (robotspec.compile.opcount rules) are reported per configuration:
the parameter block is counted apart, as the peers that the benchmarks compare
with take their (base) inertial parameters as inputs.
"""

from __future__ import annotations

import json
import keyword
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import sympy

from robotspec import __version__
from robotspec.spec.errors import RobotspecError
from robotspec.kinematics.forward import forward_kinematics, geometric_jacobian, parallel_to_previous
from robotspec.dynamics.forward import aba_program, aba_refusal, ltdl_program, torque_symbols
from robotspec.dynamics.joint_frames import acceleration_symbols, joint_frames, velocity_symbols
from robotspec.dynamics.programs import dynamics_program, plain_program
from robotspec.compile.escape import c_comment, c_identifier, c_include_name, checked_c_identifier, python_text
from robotspec.compile.opcount import OpCount, count_expr
from robotspec.spec.loader import RobotSpec
from robotspec.compile.straightline import ExpressionPrinter, Program, coriolis_from_mass_matrix, optimize, program_from_matrices

LANGUAGES = ("numpy", "c", "python")
WHAT = ("fk", "jacobian", "M", "C", "g", "tau")
REGRESSORS = ("Y", "Yb")  # on request only, not in 'all'
FORWARD = ("fd",)  # on request only, not in 'all'
PARAMETER_MODES = ("baked", "argument")
ARGUMENTS = {"fk": ("q",), "jacobian": ("q",), "M": ("q",), "C": ("q", "qd"), "g": ("q",),
             "tau": ("q", "qd", "qdd"), "Y": ("q", "qd", "qdd"), "Yb": ("q", "qd", "qdd"), "fd": ("q", "qd", "tau")}
DESCRIPTIONS = {
    "fk": "end-effector pose H_0^n (4 x 4 homogeneous transform, tool included; position in m)",
    "jacobian": "geometric Jacobian [J_v; J_omega] (6 x n, world frame; v in m/s, omega in rad/s per unit qd)",
    "M": "joint-space inertia matrix M(q) (n x n)",
    "C": "Coriolis and centrifugal matrix C(q, qd) (n x n) of the Christoffel symbols, M qdd + C qd + g = tau",
    "g": "gravity forces g(q) = dV_gravity/dq (n)",
    "Y": "dynamic regressor Y(q, qd, qdd) (n x p), tau = Y beta without springs (robotspec regressor)",
    "Yb": "base regressor Yb(q, qd, qdd) (n x b), tau = Yb beta_b without springs (robotspec regressor)",
    "tau": "inverse dynamics tau = M(q) qdd + C(q, qd) qd + g(q) + damping, friction and spring forces (n)",
    "fd": "forward dynamics qdd = M(q)^-1 (tau - C(q, qd) qd - g(q) - damping, friction and spring forces) (n), "
          "by LTDL of M or the articulated-body algorithm, whichever has fewer operations (M's pivots are not "
          "checked: a singular M gives inf or NaN)",
}


@dataclass(frozen=True)
class Function:
    """One generated function: its output matrix, the arguments it takes, whether symmetric."""

    name: str
    arguments: tuple[str, ...]
    output: sympy.ImmutableMatrix
    symmetric: bool

    @property
    def shape(self) -> tuple[int, int]:
        return self.output.shape


@dataclass(frozen=True)
class CodeModel:
    """Everything the printers need: inputs, parameters, the optimized program, functions."""

    robot: str
    source: str
    convention: str
    coordinates: tuple[str, ...]
    units: tuple[str, ...]
    inputs: Mapping[str, tuple[sympy.Symbol, ...]]
    parameters: tuple[sympy.Symbol, ...]
    defaults: tuple[float | None, ...]
    program: Program
    functions: tuple[Function, ...]
    columns: Mapping[str, tuple[str, ...]] = field(default_factory=dict)  # Y, Yb: the parameters of their columns
    routes: Mapping[str, Mapping[str, int | None]] = field(default_factory=dict)  # fd: {route: operations}, kept first

    def function(self, name: str) -> Function:
        return next(f for f in self.functions if f.name == name)

    def block(self, name: str) -> tuple[tuple, tuple]:
        """(parameter-block lines, per-configuration lines) that function ``name`` needs."""
        live = self.program.live([name])
        varying = _varying(self.program.assignments, _input_symbols(self))
        return (tuple(a for a in live if a[0] not in varying), tuple(a for a in live if a[0] in varying))

    def counts(self, name: str) -> tuple[OpCount, OpCount]:
        """(per configuration, parameter block) operation counts of function ``name``."""
        fixed, varying = self.block(name)
        function = self.function(name)
        entries = _entries(function)
        per_configuration = sum((count_expr(e) for _, e in varying), OpCount())
        per_configuration += sum((count_expr(e) for e in entries if _depends(e, varying, self)), OpCount())
        block = sum((count_expr(e) for _, e in fixed), OpCount())
        block += sum((count_expr(e) for e in entries if not _depends(e, varying, self)), OpCount())
        return per_configuration, block

    def stats(self) -> dict:
        """{name: {mul, add, func, total, parameter_block: {...}}} for every function; fd also has
        ``routes``: {route: operations per configuration (None where it does not apply)}, the kept route first."""
        result = {}
        for f in self.functions:
            per_configuration, block = self.counts(f.name)
            result[f.name] = {**per_configuration.as_dict(), "parameter_block": block.as_dict()}
            if f.name in self.routes:
                result[f.name]["routes"] = dict(self.routes[f.name])
        return result


def _input_symbols(model: CodeModel) -> set:
    return {s for symbols in model.inputs.values() for s in symbols}


def _depends(expr, varying, model) -> bool:
    names = {s for s, _ in varying} | _input_symbols(model)
    return bool(expr.free_symbols & names)


def _entries(function: Function) -> list:
    rows, cols = function.shape
    return [function.output[r, c] for r in range(rows) for c in range(cols)
            if not function.symmetric or c >= r]


def _varying(assignments, inputs) -> set:
    varying = set(inputs)
    for symbol, expr in assignments:
        if expr.free_symbols & varying:
            varying.add(symbol)
    return varying - set(inputs)


# ----------------------------------------------------------------------------
# gathering


def parse_what(text: str) -> tuple[str, ...]:
    """``fk,jacobian,M,C,g,tau,Y,Yb,fd`` or ``all`` (WHAT, without the regressors and fd) into names in that order."""
    wanted = [part.strip() for part in text.split(",") if part.strip()]
    if not wanted:
        raise RobotspecError(f"--what is empty; expected a list of {', '.join(WHAT + REGRESSORS + FORWARD)} or 'all'")
    known = WHAT + REGRESSORS + FORWARD
    unknown = [w for w in wanted if w not in known and w != "all"]
    if unknown:
        raise RobotspecError(f"--what: unknown output {', '.join(repr(u) for u in unknown)}; expected "
                             f"{', '.join(known)} or all")
    return tuple(w for w in known if w in wanted or ("all" in wanted and w in WHAT))


def code_model(spec: RobotSpec, what: Sequence[str] = WHAT, parameters: str = "baked",
               overrides: Mapping | None = None, base_parameters: bool = True,
               matrices: Mapping[str, sympy.Matrix] | None = None, route: str = "customized",
               stage: Callable[[str], None] | None = None) -> CodeModel:
    """Gather, optimize and describe the functions ``what`` of ``spec``.

    ``parameters='baked'`` substitutes every parameter's value (after
    ``overrides``, {name: value}); ``'argument'`` keeps them all as symbols,
    passed at run time as ``params``. ``matrices`` adds further functions, each
    a sympy matrix over spec.coordinates, velocity_symbols(spec),
    acceleration_symbols(spec) and the parameters. ``route='plain'`` derives tau,
    g and M by the textbook recursion with one CSE pass instead (the benchmarks'
    baseline). ``stage(text)``, when given, is told each derivation as it starts (the CLI's stage lines
    and CPU budget, robotspec.cli.progress.Stages).
    """
    stage = stage or (lambda text: None)
    if parameters not in PARAMETER_MODES:
        raise RobotspecError(f"--parameters '{parameters}' is not known; expected baked or argument")
    if parameters == "baked":
        missing = [p.name for p in spec.parameters if p.value is None and p.name not in (overrides or {})]
        if missing:
            raise RobotspecError(f"cannot bake the parameters: {', '.join(missing)} have no value; give them with "
                                 "--set NAME=VALUE or use --parameters argument")
        values = spec.parameter_values(overrides)
        symbols, defaults = (), ()
    else:
        if overrides:
            raise RobotspecError("--set gives values to bake; with --parameters argument pass them in params")
        values = {}
        symbols = tuple(p.symbol for p in spec.parameters)
        defaults = tuple(None if p.value is None else float(p.value) for p in spec.parameters)
    programs = []
    if "fk" in what or "jacobian" in what:
        stage("deriving the forward kinematics and the Jacobian")
        programs.append(_kinematic_program(spec, forward_kinematics(spec, values or None), values, what))
    dynamic = [name for name in ("tau", "g", "M") if name in what or (name == "M" and "C" in what)]
    if dynamic:
        stage(f"deriving {', '.join(dynamic)}")
        if route == "plain":
            program = plain_program(spec, values or None, dynamic)
        else:
            program = dynamics_program(spec, values or None, dynamic, base_parameters, prefix="t")
        if "C" in what:
            stage("deriving C from the mass matrix")
            program = coriolis_from_mass_matrix(program, spec.coordinates, velocity_symbols(spec))
            if "M" not in what:
                program = Program(program.assignments, {k: v for k, v in program.outputs.items() if k != "M"})
        programs.append(program)
    columns = {}
    if "Y" in what or "Yb" in what:
        stage("deriving the regressor")
        program, columns = _regressor_program(spec, values, what)
        programs.append(program)
    routes = {}
    inputs = {"q": spec.coordinates, "qd": velocity_symbols(spec), "qdd": acceleration_symbols(spec),
              "tau": torque_symbols(spec)}
    if "fd" in what:
        stage("deriving the forward dynamics (LTDL and ABA)")
        program, routes["fd"] = _forward_program(spec, values, {s for group in inputs.values() for s in group})
        programs.append(program)
    if matrices:
        for name in matrices:
            _check_function_name(name)
        extra = {name: sympy.ImmutableMatrix(m).subs(values) if values else sympy.ImmutableMatrix(m)
                 for name, m in matrices.items()}
        programs.append(program_from_matrices(extra, "e"))
    merged = Program(tuple(a for p in programs for a in p.assignments),
                     {name: m for p in programs for name, m in p.outputs.items()})
    stage("sharing common subexpressions")
    program = optimize(merged, {s for group in inputs.values() for s in group})
    order = [name for name in (*WHAT, *REGRESSORS, *FORWARD, *(matrices or {})) if name in program.outputs]
    functions = tuple(Function(name, _arguments(name, program, inputs), program.outputs[name],
                               name == "M") for name in order)
    units = tuple(_unit(spec, c) for c in spec.coordinates)
    return CodeModel(spec.name, spec.path, spec.convention, spec.coordinate_names, units, inputs, symbols,
                     defaults, program, functions, MappingProxyType(columns), MappingProxyType(routes))


def _forward_program(spec: RobotSpec, values: Mapping, inputs: set) -> tuple[Program, dict]:
    """fd by LTDL of M and by ABA (robotspec.dynamics.forward), the one with fewer operations per
    configuration once optimized; and {route: operations} (None where ABA does not apply), kept first."""
    candidates = {"ltdl": ltdl_program(spec, values or None)}
    if aba_refusal(spec, joint_frames(spec, values or None)) is None:
        candidates["aba"] = aba_program(spec, values or None)
    costs = {}
    for route, program in candidates.items():
        alone = optimize(Program(program.assignments, {"fd": program.outputs["fd"]}), inputs)
        varying = _varying(alone.assignments, inputs)
        costs[route] = sum((count_expr(e) for s, e in alone.assignments if s in varying), OpCount()).total + \
            sum((count_expr(e) for e in alone.outputs["fd"]), OpCount()).total
    kept = min(costs, key=costs.get)
    order = {kept: costs[kept], **{r: c for r, c in costs.items() if r != kept}}
    order.setdefault("aba", None)
    program = candidates[kept]
    return Program(program.assignments, {"fd": program.outputs["fd"]}), order


def _held_end_effector(spec: RobotSpec, fk, values) -> tuple[tuple, sympy.Matrix]:
    """(assignments, H_0^n tool): the end-effector link's frame entries held in symbols f<k>, then
    times the tool, so that a tool offset multiplies the frame's entries instead of being
    distributed over their terms (sympy writes 0.08 (a + b) as 0.08 a + 0.08 b, and CSE then
    cannot share a + b with the rotation). Without a tool: H_0^n itself."""
    tool = spec.tool.subs(values) if values else spec.tool
    if tool == sympy.eye(4):
        return (), fk.end_effector
    frame = fk.frame(spec.end_effector)
    held, entries = [], []
    for entry in frame:
        if entry.is_number:
            entries.append(entry)
        else:
            symbol = sympy.Symbol(f"f{len(held)}")
            held.append((symbol, entry))
            entries.append(symbol)
    return tuple(held), sympy.ImmutableMatrix(4, 4, entries) * tool


def _kinematic_program(spec: RobotSpec, fk, values, what) -> Program:
    """fk and/or the Jacobian as one program, in whichever of their equal forms compiles to the
    fewest operations (the generated functions' own counts, summed): H_0^n with or without the end-effector frame held (:func:`_held_end_effector`);
    J as products of the frames' entries (they share the frames' subexpressions) or, on an arm with
    parallel joint axes, simplified (expanded, sums of angles recombined: the UR's z row loses its
    hidden c1^2 + s1^2). All are robotspec.kinematics.forward's fk and geometric_jacobian."""
    ends = [((), fk.end_effector)]
    if "fk" in what:
        held = _held_end_effector(spec, fk, values)
        ends += [held] if held[0] else []
    jacobians = [None]
    if "jacobian" in what:
        jacobians = [geometric_jacobian(fk, simplify=False)]
        if any(parallel_to_previous(spec, link) for link in spec.links):
            jacobians.append(geometric_jacobian(fk))
    inputs = set(spec.coordinates)
    best = None
    for held, end in ends:
        for jacobian in jacobians:
            matrices = {**({"fk": end} if "fk" in what else {}), **({"jacobian": jacobian} if "jacobian" in what else {})}
            program = program_from_matrices(matrices, "k")
            program = Program(held + program.assignments, program.outputs)
            optimized = optimize(program, inputs) if len(ends) * len(jacobians) > 1 else None
            cost = sum(optimized.count([name]).total for name in matrices) if optimized else 0   # each function alone
            if best is None or cost < best[0]:
                best = (cost, program)
    return best[1]


def _regressor_program(spec: RobotSpec, values: Mapping, what) -> tuple[Program, dict]:
    """Y and/or Yb of robotspec.identify.regressor (base parameters derived first), and their columns' names."""
    from robotspec.identify.base_parameters import base_parameters
    from robotspec.identify.regressor import regressor_program, standard_parameters
    standard = standard_parameters(spec)
    base = base_parameters(spec, standard, values or None) if "Yb" in what else None
    program = regressor_program(spec, standard, values or None, base)
    kept = {name: m for name, m in program.outputs.items() if name in what}
    columns = {"Y": tuple(p.name for p in standard)}
    if base is not None:
        columns["Yb"] = tuple(p.name for p in base.parameters)
    return Program(program.assignments, kept), {name: columns[name] for name in kept}


RESERVED_NAMES = frozenset({*WHAT, "np", "math", "COORDINATES", "PARAMETERS", "PARAMETER_DEFAULTS"})


def _check_function_name(name: str) -> None:
    """A further function's name must be a C and Python identifier of its own (no clash, no keyword)."""
    if (name in RESERVED_NAMES or name.startswith("_") or keyword.iskeyword(name)
            or checked_c_identifier(name, "function name") != name):
        raise RobotspecError(f"function name {name!r} is taken or reserved ({', '.join(sorted(RESERVED_NAMES))}, "
                             "names starting with _, Python keywords); choose another")


def _arguments(name: str, program: Program, inputs) -> tuple[str, ...]:
    if name in ARGUMENTS:
        return ARGUMENTS[name]
    used = set().union(*(e.free_symbols for _, e in program.live([name])),
                       *(e.free_symbols for e in program.outputs[name]))
    return tuple(arg for arg in ("q", "qd", "qdd", "tau") if arg == "q" or used & set(inputs[arg]))


def _unit(spec: RobotSpec, coordinate) -> str:
    kinds = {link.joint for link in spec.links if link.joint_value.has(coordinate)}
    return {frozenset({"revolute"}): "rad", frozenset({"prismatic"}): "m"}.get(frozenset(kinds), "rad or m")




# ----------------------------------------------------------------------------
# printing

def _counts_table(model: CodeModel, prefix: str) -> list[str]:
    lines = [f"{prefix}Operation counts per configuration (robotspec.compile.opcount: x**2 one mul, negation free,",
             f"{prefix}common subexpressions once); the parameter block runs once per call:",
             f"{prefix}  {'function':<10}{'mul':>6}{'add':>6}{'func':>6}{'total':>7}   parameter block (total)"]
    for f in model.functions:
        per, block = model.counts(f.name)
        lines.append(f"{prefix}  {f.name:<10}{per.mul:>6}{per.add:>6}{per.func:>6}{per.total:>7}   {block.total}")
    return lines


def _signature_doc(model: CodeModel, function: Function, escape) -> list[str]:
    """The function's documentation lines; every user string passed through ``escape`` (codegen.escape)."""
    n = len(model.coordinates)
    dims = {"q": "", "qd": "/s", "qdd": "/s^2"}
    forces = {"rad": "N m", "m": "N", "rad or m": "N m|N"}
    lines = [DESCRIPTIONS.get(function.name, f"{function.name} ({function.shape[0]} x {function.shape[1]})") + "."]
    if function.name in model.columns:
        lines.append(f"columns ({len(model.columns[function.name])}): {', '.join(model.columns[function.name])}")
    for arg in function.arguments:
        units = ", ".join(f"{escape(c)} [{forces[u] if arg == 'tau' else u.replace(' or ', '|') + dims[arg]}]"
                          for c, u in zip(model.coordinates, model.units))
        lines.append(f"{arg} ({n}): {units}")
    if model.parameters:
        lines.append(f"params ({len(model.parameters)}): {', '.join(escape(s.name) for s in model.parameters)} "
                     "(the spec's parameters, SI units)")
    return lines


def _header_lines(model: CodeModel, lang: str, escape) -> list[str]:
    """The file header's lines; every user string passed through ``escape`` (codegen.escape)."""
    coordinates = ", ".join(f"{escape(c)} [{u}]" for c, u in zip(model.coordinates, model.units))
    mode = ("parameters: an argument, params = (" + ", ".join(escape(s.name) for s in model.parameters) + ")"
            if model.parameters else "parameters: baked in as numbers")
    shapes = ("Each function takes one configuration (arrays of shape (n,)) or a batch (N, n) and returns\n"
              "arrays of shape (rows, cols) or (N, rows, cols), vectors (n,) or (N, n)."
              if lang == "numpy" else
              "Matrices are returned row-major (out[r*cols + c])." if lang == "c" else
              "Each function takes sequences of floats and returns lists (matrices as lists of rows).")
    return [f"{escape(model.robot)}: {', '.join(f.name for f in model.functions)}, generated by robotspec "
            f"{__version__}",
            f"from {escape(model.source)} ({model.convention} DH). Do not edit: regenerate with `robotspec codegen`.",
            "",
            f"Coordinates (argument order): {coordinates}.",
            f"Units: SI as in the spec; {mode}.",
            *shapes.split("\n"),
            "",
            *_counts_table(model, "")]


def _python_like(model: CodeModel, lang: str) -> str:
    numpy = lang == "numpy"
    out = ['"""' + "\n".join(_header_lines(model, lang, python_text)).rstrip() + '\n"""', ""]
    out.append("import numpy as np" if numpy else "import math")
    out += ["", f"COORDINATES = {tuple(model.coordinates)!r}"]
    if model.parameters:
        out.append(f"PARAMETERS = {tuple(s.name for s in model.parameters)!r}")
        out.append(f"PARAMETER_DEFAULTS = {model.defaults!r}  # the spec's values; None = symbolic")
    n = len(model.coordinates)
    if numpy:
        out += ["", "", "def _arrays(*arrays):",
                '    """The inputs as float arrays with n entries in the last axis, and their batch shape."""',
                "    arrays = [np.asarray(a, dtype=float) for a in arrays]",
                "    for a in arrays:",
                f"        if a.shape[-1:] != ({n},):",
                f"            raise ValueError(f'expected an array of shape ({n},) or (N, {n}); got {{a.shape}}')",
                "    return np.broadcast_shapes(*(a.shape[:-1] for a in arrays)), arrays"]
    if model.parameters:
        out += ["", "", "def _params(params):",
                f"    if len(params) != {len(model.parameters)}:",
                f"        raise ValueError(f'expected {len(model.parameters)} parameters {{PARAMETERS}}; got "
                "{len(params)}')",
                "    return [float(p) for p in params]"]
    for function in model.functions:
        out += ["", ""] + _python_function(model, function, numpy)
    return "\n".join(out) + "\n"


def _names(model: CodeModel, function: Function, lang: str) -> dict:
    names = {}
    for arg in model.inputs:
        for i, s in enumerate(model.inputs[arg]):
            names[s] = f"{arg}[{i}]" if lang == "c" else f"{arg}_{i}"
    for i, s in enumerate(model.parameters):
        names[s] = f"p[{i}]" if lang == "c" else f"p_{i}"
    for symbol, _ in model.program.assignments:
        names[symbol] = symbol.name
    return names


def _python_function(model: CodeModel, function: Function, numpy: bool) -> list[str]:
    lang = "numpy" if numpy else "python"
    names = _names(model, function, lang)
    printer = ExpressionPrinter(lang, names)
    arguments = list(function.arguments) + (["params"] if model.parameters else [])
    per, block = model.counts(function.name)
    doc = _signature_doc(model, function, python_text)
    doc.append(f"Operations per configuration: {per.mul} mul, {per.add} add, {per.func} func ({per.total}); "
               f"parameter block {block.total}.")
    lines = [f"def {function.name}({', '.join(arguments)}):", '    """' + doc[0]]
    lines += ["", *("    " + d for d in doc[1:]), '    """']
    fixed, varying = model.block(function.name)
    used = set().union(*(e.free_symbols for _, e in fixed + varying), *(e.free_symbols for e in function.output))
    if numpy:
        lines.append(f"    shape, ({', '.join(function.arguments)},) = _arrays({', '.join(function.arguments)})")
    if model.parameters:
        lines.append("    p = _params(params)")
    for arg in function.arguments:
        for i, s in enumerate(model.inputs[arg]):
            if s in used:
                lines.append(f"    {arg}_{i} = {arg}[..., {i}]" if numpy else f"    {arg}_{i} = {arg}[{i}]")
    for i, s in enumerate(model.parameters):
        if s in used:
            lines.append(f"    p_{i} = p[{i}]")
    assignments = fixed + varying
    dead = _dead_after(assignments, function.output) if numpy else {}
    for k, (symbol, expr) in enumerate(assignments):
        lines.append(f"    {symbol.name} = {printer(expr)}")
        if k in dead:
            lines.append(f"    del {', '.join(names[s] for s in dead[k])}")
    rows, cols = function.shape
    vector = cols == 1
    if numpy:
        tail = f"({rows},)" if vector else f"({rows}, {cols})"
        lines.append(f"    out = np.empty(shape + {tail})")
        for r in range(rows):
            for c in range(cols):
                if function.symmetric and c < r:
                    continue
                text = printer(function.output[r, c])
                target = f"out[..., {r}]" if vector else f"out[..., {r}, {c}]"
                if function.symmetric and c > r:
                    target += f" = out[..., {c}, {r}]"
                lines.append(f"    {target} = {text}")
        lines.append("    return out")
    else:
        if vector:
            entries = ", ".join(printer(function.output[r, 0]) for r in range(rows))
            lines.append(f"    return [{entries}]")
        else:
            lines.append("    return [")
            for r in range(rows):
                lines.append(f"        [{', '.join(printer(function.output[r, c]) for c in range(cols))}],")
            lines.append("    ]")
    return lines


def _dead_after(assignments, output) -> dict[int, list]:
    """{k: the names last read by assignment k}, outputs' names excepted: deleted after line k, so that
    a batch holds only its live intermediates (the Panda's fd over 10,000 states: 4.2 -> 1.2 us a state,
    its 676 arrays of 80 kB no longer all alive at once; bench/README.md, "Forward dynamics")."""
    kept = set().union(*(e.free_symbols for e in output))
    last = {}
    for k, (_, expr) in enumerate(assignments):
        for s in expr.free_symbols:
            last[s] = k
    dead: dict[int, list] = {}
    for s, k in last.items():
        if s not in kept:
            dead.setdefault(k, []).append(s)
    return {k: sorted(symbols, key=lambda s: s.name) for k, symbols in dead.items()}


def _c_prototype(model: CodeModel, function: Function, prefix: str) -> str:
    n = len(model.coordinates)
    args = [f"const double {arg}[{n}]" for arg in function.arguments]
    if model.parameters:
        args.append(f"const double p[{len(model.parameters)}]")
    rows, cols = function.shape
    args.append(f"double out[{rows * cols}]")
    return f"void {prefix}_{function.name}({', '.join(args)})"


def _c_header(model: CodeModel, prefix: str) -> str:
    guard = prefix.upper() + "_H"
    lines = ["/*", *(f" * {line}".rstrip() for line in _header_lines(model, "c", c_comment)), " */",
             f"#ifndef {guard}", f"#define {guard}", ""]
    if model.parameters:
        lines.append(f"#define {prefix.upper()}_PARAMETERS {len(model.parameters)}  "
                     f"/* p = {', '.join(c_comment(s.name) for s in model.parameters)} */")
        lines.append("")
    for function in model.functions:
        per, block = model.counts(function.name)
        doc = _signature_doc(model, function, c_comment)
        rows, cols = function.shape
        doc.append(f"out ({rows} x {cols}{', row-major' if cols > 1 else ''}).")
        doc.append(f"Operations per configuration: {per.mul} mul, {per.add} add, {per.func} func ({per.total}); "
                   f"parameter block {block.total}.")
        lines += ["/*", *(f" * {d}" for d in doc), " */", _c_prototype(model, function, prefix) + ";", ""]
    lines.append(f"#endif /* {guard} */")
    return "\n".join(lines) + "\n"


def _c_source(model: CodeModel, header: str | None, prefix: str) -> str:
    lines = [f"/* {c_comment(model.robot)}: generated by robotspec {__version__} from {c_comment(model.source)}; "
             "see the header. */",
             "#include <math.h>"]
    if header:
        lines.append(f'#include "{c_include_name(header)}"')
    for function in model.functions:
        printer = ExpressionPrinter("c", _names(model, function, "c"))
        fixed, varying = model.block(function.name)
        lines += ["", _c_prototype(model, function, prefix), "{"]
        for symbol, expr in fixed + varying:
            lines.append(f"    const double {symbol.name} = {printer(expr)};")
        rows, cols = function.shape
        for r in range(rows):
            for c in range(cols):
                if function.symmetric and c < r:
                    lines.append(f"    out[{r * cols + c}] = out[{c * cols + r}];")
                    continue
                lines.append(f"    out[{r * cols + c}] = {printer(function.output[r, c])};")
        lines.append("}")
    return "\n".join(lines) + "\n"


def c_prefix(model: CodeModel, prefix: str | None = None) -> str:
    """The C symbols' prefix: ``prefix`` (checked to be a C identifier) or the robot's name made one."""
    return c_identifier(model.robot) if prefix is None else checked_c_identifier(prefix)


def render(model: CodeModel, lang: str, header_name: str | None = None, prefix: str | None = None) -> dict[str, str]:
    """The generated files: {"source": text} (numpy, python) or {"header": .h, "source": .c} (c).

    For C, ``header_name`` is the file name the source includes; without one the
    header's declarations come first in a single self-contained source. C
    symbols are ``PREFIX_fk``, ``PREFIX_tau``, ... with :func:`c_prefix`'s
    prefix, the include guard ``PREFIX_H`` (upper case).
    """
    if lang not in LANGUAGES:
        raise RobotspecError(f"--lang '{lang}' is not known; expected one of {', '.join(LANGUAGES)}")
    if lang != "c":
        if prefix is not None:
            raise RobotspecError("--prefix names the C symbols; it applies to --lang c only")
        return {"source": _python_like(model, lang)}
    prefix = c_prefix(model, prefix)
    header = _c_header(model, prefix)
    if header_name:
        return {"header": header, "source": _c_source(model, header_name, prefix)}
    return {"source": header + "\n" + _c_source(model, None, prefix)}


def header_path(source: str) -> str:
    """The C header that goes with the source file ``source``: the same path with the extension .h."""
    header = os.path.splitext(source)[0] + ".h"
    if os.path.abspath(header) == os.path.abspath(source):
        raise RobotspecError(f"-o {source}: the C source would overwrite its own header; name it FILE.c")
    return header


def default_parameters(spec: RobotSpec, overrides: Mapping | None = None) -> str:
    """'baked' when every parameter has a value (after ``overrides``), else 'argument'."""
    given = set(overrides or {})
    return "baked" if all(p.value is not None or p.name in given for p in spec.parameters) else "argument"


def stats_text(model: CodeModel, fmt: str) -> str:
    """``--stats``: the operation counts as a table or JSON {name: {mul, add, func, total, parameter_block}}."""
    if fmt == "json":
        return json.dumps(model.stats(), indent=2) + "\n"
    lines = [f"{model.robot} ({'parameters as an argument' if model.parameters else 'parameters baked'})",
             *_counts_table(model, "")]
    for name, routes in model.routes.items():
        kept = next(iter(routes))
        words = {"ltdl": "LTDL of M", "aba": "articulated-body algorithm"}
        counted = ", ".join(f"{words[r]} {c if c is not None else 'does not apply'}" for r, c in routes.items())
        lines.append(f"{name} routes (operations per configuration before sharing with other functions): {counted}; "
                     f"kept: {words[kept]}")
    return "\n".join(lines) + "\n"
