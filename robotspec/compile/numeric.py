"""Symbolic matrices -> one vectorized NumPy function over a batch of inputs.

:func:`compile_kernel` takes ``{name: sympy Matrix}`` (frames H_0^i, a
Jacobian, D(q), g(q), ...), the input symbols (usually the coordinates
q1..qn) and the parameters' values, and returns a :class:`Kernel`. Calling it
with an array of shape (N, len(inputs)) evaluates every matrix at the N input
rows in one pass and returns ``{name: array (N, rows, cols)}``::

    kernel = compile_kernel({"H": fk.end_effector}, spec.coordinates, spec.parameter_values())
    kernel(q)["H"]          # (N, 4, 4)

How: parameter values are substituted once, before anything else; the
matrices become one straight-line program optimized and printed by the same
code generator as ``robotspec codegen --lang numpy`` (robotspec.compile.straightline:
one CSE pass over every entry of every matrix, so c1 = cos(q1) is computed
once per batch for every frame and the Jacobian), as the body of one Python
function whose every line is an array operation over the whole batch. Nothing
is substituted into sympy per configuration.

The generated source holds no user text: inputs are renamed ``_x0, _x1, ...``
and subexpressions ``x0, x1, ...`` before printing, so only numbers, those
names and numpy functions reach ``exec``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
import sympy

from robotspec.spec.errors import RobotspecError
from robotspec.compile.straightline import ExpressionPrinter, Program, optimize, program_from_matrices

BLOCK = 2048
"""Rows evaluated per pass: the subexpressions of one block stay in cache."""


@dataclass(frozen=True)
class Kernel:
    """A compiled batch evaluator of named matrices.

    ``inputs`` are the symbols in the column order of the input array;
    ``shapes`` maps each output name to its (rows, cols); ``source`` is the
    generated Python (kept for inspection and for codegen to reuse).
    """

    inputs: tuple[sympy.Symbol, ...]
    shapes: Mapping[str, tuple[int, int]]
    source: str
    operations: int
    _function: Callable[[np.ndarray], np.ndarray] = field(repr=False, compare=False)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.shapes)

    def __call__(self, values) -> dict[str, np.ndarray]:
        """{name: (N, rows, cols) float64 array} at the rows of ``values`` (N, len(inputs)).

        A single row of shape (len(inputs),) is taken as N = 1. A complex array gives
        complex results (the kernel is analytic where its functions are: complex-step
        derivatives, robotspec.compile.pointwise).
        """
        batch = np.asarray(values)
        batch = batch.astype(complex if np.iscomplexobj(batch) else float, copy=False)
        if batch.ndim == 1:
            batch = batch[None, :]
        if batch.ndim != 2 or batch.shape[1] != len(self.inputs):
            raise ValueError(f"expected an array of shape (N, {len(self.inputs)}) for inputs "
                             f"{', '.join(s.name for s in self.inputs)}; got {batch.shape}")
        flat = np.empty((len(batch), sum(rows * cols for rows, cols in self.shapes.values())), dtype=batch.dtype)
        for start in range(0, len(batch), BLOCK):
            flat[start:start + BLOCK] = self._function(batch[start:start + BLOCK])
        result, start = {}, 0
        for name, (rows, cols) in self.shapes.items():
            size = rows * cols
            result[name] = flat[:, start:start + size].reshape(len(batch), rows, cols)
            start += size
        return result


def compile_kernel(matrices: Mapping[str, sympy.MatrixBase], inputs: Sequence[sympy.Symbol],
                   values: Mapping[sympy.Symbol, sympy.Expr] | None = None) -> Kernel:
    """Compile ``matrices`` into one vectorized :class:`Kernel` of ``inputs``.

    ``values`` (symbol -> number) is substituted into every entry first. Any
    symbol left that is not an input is an error naming it: a parameter with
    no value cannot be evaluated.
    """
    inputs = tuple(inputs)
    placeholders = {symbol: sympy.Symbol(f"_x{i}") for i, symbol in enumerate(inputs)}
    substitution = {**dict(values or {}), **placeholders}
    shapes, entries = {}, []
    for name, matrix in matrices.items():
        matrix = sympy.Matrix(matrix)
        shapes[name] = matrix.shape
        entries.extend(entry.xreplace(substitution) for entry in matrix)
    unknown = set().union(*(entry.free_symbols for entry in entries)) - set(placeholders.values())
    if unknown:
        names = sorted(symbol.name for symbol in unknown)
        raise RobotspecError(f"no numeric value for {', '.join(names)}; give "
                             f"{'it' if len(names) == 1 else 'each'} a value (--set NAME=VALUE)")
    source, operations = _source(entries, len(inputs))
    namespace = {"np": np}
    exec(compile(source, "<robotspec.compile.numeric kernel>", "exec"), namespace)  # generated, no user text
    return Kernel(inputs, MappingProxyType(shapes), source, operations, namespace["kernel"])


def _source(entries: list[sympy.Expr], inputs: int) -> tuple[str, int]:
    """The Python source of ``kernel(q) -> (N, len(entries))`` and its operation count."""
    placeholders = {sympy.Symbol(f"_x{i}") for i in range(inputs)}
    column = sympy.ImmutableMatrix(len(entries), 1, entries)
    program = optimize(program_from_matrices({"out": column}, "e"), placeholders)
    names = {symbol: symbol.name for symbol in placeholders}
    names.update({symbol: symbol.name for symbol, _ in program.assignments})
    printer = ExpressionPrinter("numpy", names)
    lines = ["def kernel(q):"]
    lines += [f"    _x{i} = q[:, {i}]" for i in range(inputs)]
    lines += [f"    {symbol.name} = {printer(expr)}" for symbol, expr in program.assignments]
    lines.append(f"    out = np.zeros((q.shape[0], {len(entries)}), dtype=q.dtype)")
    lines += [f"    out[:, {k}] = {printer(expr)}" for k, expr in enumerate(program.outputs["out"]) if expr != 0]
    lines.append("    return out")
    return "\n".join(lines) + "\n", program.count().total


def program_lines(program: Program, names: Sequence[str], inputs: Sequence[sympy.Symbol],
                  values: Mapping[sympy.Symbol, sympy.Expr] | None = None):
    """(lines, entries, shapes, known) of the outputs ``names``: the live assignments and the output entries
    with ``values`` substituted, inputs renamed ``_x0, _x1, ...`` and intermediates ``x0, x1, ...`` (no user
    text reaches a printed kernel); ``known`` is the set of those names. A symbol left that is neither
    is an error naming it."""
    inputs = tuple(inputs)
    placeholders = {symbol: sympy.Symbol(f"_x{i}") for i, symbol in enumerate(inputs)}
    substitution = {**dict(values or {}), **placeholders}
    live = program.live(names)
    renamed = {symbol: sympy.Symbol(f"x{k}") for k, (symbol, _) in enumerate(live)}
    substitution.update(renamed)
    lines = [(renamed[symbol], expr.xreplace(substitution)) for symbol, expr in live]
    shapes, entries = {}, []
    for name in names:
        matrix = program.outputs[name]
        shapes[name] = matrix.shape
        entries.extend(sympy.sympify(entry).xreplace(substitution) for entry in matrix)
    known = set(placeholders.values()) | set(renamed.values())
    unknown = set().union(*(e.free_symbols for _, e in lines), *(e.free_symbols for e in entries)) - known
    if unknown:
        names_left = sorted(symbol.name for symbol in unknown)
        raise RobotspecError(f"no numeric value for {', '.join(names_left)}; give "
                             f"{'it' if len(names_left) == 1 else 'each'} a value (--set NAME=VALUE)")
    return lines, entries, shapes, known


def compile_program(program: Program, names: Sequence[str], inputs: Sequence[sympy.Symbol],
                    values: Mapping[sympy.Symbol, sympy.Expr] | None = None) -> Kernel:
    """A :class:`Kernel` of the outputs ``names`` of a straight-line ``program``, printed line by line.

    The program is already shared (robotspec.dynamics' customized recursions), so
    its live assignments are printed as they are, without another CSE pass.
    ``values`` is substituted first; a symbol left that is not an input is an error.
    """
    inputs = tuple(inputs)
    lines, entries, shapes, known = program_lines(program, names, inputs, values)
    printer = ExpressionPrinter("numpy", {s: s.name for s in known})
    source = ["def kernel(q):"]
    source += [f"    _x{i} = q[:, {i}]" for i in range(len(inputs))]
    source += [f"    {symbol.name} = {printer(expr)}" for symbol, expr in lines]
    source.append(f"    out = np.zeros((q.shape[0], {len(entries)}))")
    source += [f"    out[:, {k}] = {printer(expr)}" for k, expr in enumerate(entries) if expr != 0]
    source.append("    return out")
    text = "\n".join(source) + "\n"
    namespace = {"np": np}
    exec(compile(text, "<robotspec.compile.numeric program>", "exec"), namespace)  # generated, no user text
    operations = Program(tuple(lines), {"out": sympy.ImmutableMatrix(len(entries), 1, entries)}).count().total
    return Kernel(inputs, MappingProxyType(shapes), text, operations, namespace["kernel"])
