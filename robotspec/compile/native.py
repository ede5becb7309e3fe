"""A straight-line program -> one function of one input row, for loops that cannot batch.

A time integrator evaluates the dynamics at one state, then the next: NumPy's batch
kernels (robotspec.compile.numeric) spend a microsecond per line on a row of one.
:func:`compile_scalar` prints the program's live lines as C99 (the same printer as
``robotspec codegen --lang c``), compiles them with the system's C compiler
(``cc -O2``, or ``$CC``) into a shared library loaded through ctypes, and falls back to
the same lines as plain Python (``math``) when there is no compiler. Either way the
source holds no user text: inputs are ``_x0, _x1, ...`` and intermediates ``x0, x1, ...``
(robotspec.compile.numeric.program_lines), so only numbers, those names and math functions are
compiled.

Compiled libraries are kept under ``$XDG_CACHE_HOME/robotspec/kernels`` (default
``~/.cache/...``; robotspec.compile.kernel_cache: private to the user, each file checked
before it is loaded, named by the SHA-256 of source, compiler and flags; off with
``ROBOTSPEC_KERNEL_CACHE=off``), so a second run of the same spec does not compile again;
:func:`cached_scalar` also remembers which library a derivation gave (keyed by what the
caller derives from and robotspec's own source), so a second run does not derive either.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import json
import os
import shutil
import subprocess
import tempfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import sympy

from robotspec.compile import kernel_cache
from robotspec.compile.numeric import program_lines
from robotspec.compile.straightline import ExpressionPrinter, Program
from robotspec.spec.errors import RobotspecError
from robotspec.spec.output import write_file

COMPILE_TIMEOUT = 120
"""Seconds the C compiler may take before the Python lines are used instead."""


@dataclass(frozen=True)
class ScalarKernel:
    """``kernel(x)`` -> the outputs' entries (row-major, in ``names`` order) at one input row ``x``.

    ``native`` says whether the lines run as compiled C (else as Python); ``shapes`` maps
    each output to its (rows, cols); ``operations`` counts the printed lines' operations.
    """

    inputs: tuple[sympy.Symbol, ...]
    shapes: Mapping[str, tuple[int, int]]
    operations: int
    native: bool
    _function: Callable = field(repr=False, compare=False)
    library: str | None = None
    """The compiled library's file name in the kernel cache (None: not cached)."""
    address: int | None = None
    """The address of the compiled ``void kernel(const double *x, double *out)`` (None: Python lines),
    for C loops that call it (robotspec.simulate.native_loop); valid while the kernel lives."""

    def __call__(self, x) -> np.ndarray:
        return self._function(x)

    def offsets(self) -> dict[str, slice]:
        """{name: slice of the flat result}."""
        out, at = {}, 0
        for name, (rows, cols) in self.shapes.items():
            out[name] = slice(at, at + rows * cols)
            at += rows * cols
        return out


def compile_scalar(program: Program, names: Sequence[str], inputs: Sequence[sympy.Symbol],
                   values: Mapping | None = None, native: bool = True) -> ScalarKernel:
    """A :class:`ScalarKernel` of the outputs ``names`` of ``program`` (``values`` substituted first).

    ``native=False`` (or no C compiler) gives the Python lines.
    """
    inputs = tuple(inputs)
    lines, entries, shapes, known = program_lines(program, names, inputs, values)
    operations = Program(tuple(lines), {"out": sympy.ImmutableMatrix(len(entries), 1, entries)}).count().total
    built = _native(lines, entries, known, len(inputs)) if native else None
    if built is None:
        return ScalarKernel(inputs, shapes, operations, False, _python(lines, entries, known, len(inputs)))
    (function, address), library = built
    return ScalarKernel(inputs, shapes, operations, True, function, library, address)


def _python(lines, entries, known, inputs: int):
    printer = ExpressionPrinter("python", {s: s.name for s in known})
    source = ["def kernel(q):"]
    source += [f"    _x{i} = q[{i}]" for i in range(inputs)]
    source += [f"    {symbol.name} = {printer(expr)}" for symbol, expr in lines]
    source.append("    return [" + ", ".join(printer(e) for e in entries) + "]")
    namespace = {"math": __import__("math")}
    exec(compile("\n".join(source) + "\n", "<robotspec.compile.native kernel>", "exec"), namespace)  # no user text
    kernel = namespace["kernel"]

    def call(x):
        return np.array(kernel([float(v) for v in x]))
    return call


def _c_source(lines, entries, known, inputs: int) -> str:
    printer = ExpressionPrinter("c", {s: s.name for s in known})
    source = ["#include <math.h>", "void kernel(const double *q, double *out)", "{"]
    source += [f"    const double _x{i} = q[{i}];" for i in range(inputs)]
    source += [f"    const double {symbol.name} = {printer(expr)};" for symbol, expr in lines]
    source += [f"    out[{k}] = {printer(e)};" for k, e in enumerate(entries)]
    source.append("}")
    return "\n".join(source) + "\n"


FLAGS = ("-O2", "-shared", "-fPIC")
"""The C compiler's flags for a kernel (with ``-lm``); part of a cached library's name."""


def compiler() -> str | None:
    """``$CC``, else cc, gcc or clang on the PATH; None without one."""
    return os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")


def build_library(source: str, cache: str | None, work: str) -> str | None:
    """The path of ``source`` compiled as a shared library: the cached one when a trusted copy is kept
    (robotspec.compile.kernel_cache), else compiled in ``work`` (a private temporary directory) and,
    with a cache, moved into it. None without a compiler or when it fails."""
    cc = compiler()
    if not cc:
        return None
    if cache:
        library = os.path.join(cache, kernel_cache.library_name(source, cc, FLAGS))
        if kernel_cache.trusted(library):
            return library
    path = os.path.join(work, "kernel.c")
    with open(path, "w") as handle:
        handle.write(source)
    built = os.path.join(work, "kernel.so")
    try:
        subprocess.run([cc, *FLAGS, "-o", built, path, "-lm"], check=True, capture_output=True,
                       timeout=COMPILE_TIMEOUT)
    except (OSError, subprocess.SubprocessError):
        return None
    if not cache:
        return built
    os.chmod(built, 0o700)
    try:
        os.replace(built, library)   # over a planted file or link, never through it
    except OSError:
        return built
    return library


def _native(lines, entries, known, inputs: int):
    """(call, library file name in the cache or None) of the lines compiled as C, or None without a compiler."""
    source = _c_source(lines, entries, known, inputs)
    cache = kernel_cache.directory()
    with tempfile.TemporaryDirectory(prefix="robotspec-kernel-") as work:
        library = build_library(source, cache, work)
        if library is None:
            return None
        call = _load(library, inputs, len(entries))   # loaded before the temporary directory goes
    kept = cache is not None and os.path.dirname(library) == cache
    return call, (os.path.basename(library) if kept else None)


def _load(library: str, inputs: int, size: int):
    """(call, address of the C function): ``call(x)`` copies x in and the outputs out."""
    function = ctypes.CDLL(library).kernel
    pointer = ctypes.POINTER(ctypes.c_double)
    function.restype = None
    row, out = np.zeros(max(inputs, 1)), np.zeros(max(size, 1))
    row_pointer, out_pointer = row.ctypes.data_as(pointer), out.ctypes.data_as(pointer)

    def call(x):
        row[:inputs] = x
        function(row_pointer, out_pointer)
        return out[:size].copy()
    call.function = function   # the library stays loaded while the call lives
    return call, ctypes.cast(function, ctypes.c_void_p).value


@functools.lru_cache(maxsize=None)
def _source_digest() -> str:
    """SHA-256 of robotspec's own source files: a cached kernel is valid only for the code that derived it."""
    digest = hashlib.sha256()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    for directory, folders, files in sorted(os.walk(root)):
        folders.sort()
        for name in sorted(files):
            if name.endswith(".py"):
                with open(os.path.join(directory, name), "rb") as handle:
                    digest.update(name.encode() + handle.read())
    return digest.hexdigest()


def cached_scalar(key: str, build: Callable[[], tuple], native: bool = True) -> ScalarKernel:
    """``compile_scalar(*build())``, remembered in the kernel cache under ``key`` (with robotspec's source
    digest): a later call with the same key loads the compiled library without deriving anything.

    ``key`` must name everything the program depends on (the spec's content hash, the values, the
    outputs). Without a compiler or a usable cache this is compile_scalar.
    """
    cache = kernel_cache.directory() if native else None
    cc = compiler()
    built_by = f"{kernel_cache.compiler_identity(cc)}\n{' '.join(FLAGS)}" if cache and cc else ""
    name = hashlib.sha256(f"{_source_digest()}\n{built_by}\n{key}".encode()).hexdigest()[:32]
    entry = os.path.join(cache, f"{name}.json") if cache else None
    if entry and kernel_cache.trusted(entry):
        try:
            with open(entry) as handle:
                meta = json.load(handle)
            library = os.path.join(cache, os.path.basename(str(meta["library"])))
            shapes = {str(k): (int(r), int(c)) for k, (r, c) in meta["shapes"].items()}
            inputs = tuple(sympy.Symbol(str(s)) for s in meta["inputs"])
            if kernel_cache.trusted(library):
                size = sum(r * c for r, c in shapes.values())
                function, address = _load(library, len(inputs), size)
                return ScalarKernel(inputs, shapes, int(meta["operations"]), True, function, meta["library"], address)
        except (OSError, ValueError, KeyError, TypeError):
            pass
    kernel = compile_scalar(*build(), native=native)
    if entry and kernel.native and kernel.library:
        meta = {"library": kernel.library, "shapes": {k: list(v) for k, v in kernel.shapes.items()},
                "inputs": [s.name for s in kernel.inputs], "operations": kernel.operations}
        try:
            write_file(entry, json.dumps(meta))  # whole or not at all, never through a planted link
            os.chmod(entry, 0o600)
        except (RobotspecError, OSError):
            pass
    return kernel
