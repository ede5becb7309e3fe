"""Measured samples for identification: DATA.csv files read in chunks, memory bounded.

Columns are found by name in the header (q1.., q1_dot.., q1_ddot.., tau_q1..; others,
such as ``t``, are allowed and ignored but ``t``); a UTF-8 byte order mark before the
header is skipped. Every cell of a needed column must be a decimal number
(``-1.5``, ``2e-3``; no ``1_000``, ``0x10``, ``inf`` or ``nan``) that is finite.

The file is parsed by pyarrow's streaming CSV reader in blocks of ``BLOCK`` bytes, so
memory is bounded by the block, not by the file's rows; a bad cell is then located
(file, row with the header as row 1, column) by a second, line-by-line scan with
the same rules, which only an error pays for.
"""

from __future__ import annotations

import collections
import csv
import math
import os
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from robotspec.spec.errors import RobotspecError
from robotspec.spec.loader import RobotSpec

BLOCK = 1 << 22
"""Bytes of CSV parsed at a time (a few thousand rows of a 7-axis arm)."""
NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


@dataclass(frozen=True)
class Samples:
    """Measured samples: (N, n) arrays of q, qd, qdd and tau (None when the file has no torques)."""

    path: str
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray | None
    time: np.ndarray | None
    first_row: int = 2  # the file's row of the first sample (the header is row 1)

    @property
    def count(self) -> int:
        return len(self.q)

    def rows(self) -> np.ndarray:
        return np.hstack([self.q, self.qd, self.qdd])


def sample_columns(spec: RobotSpec, names: Sequence[str] | None = None) -> tuple[list[str], list[str], list[str], list[str]]:
    """The column names of DATA.csv: q1 ..., q1_dot ..., q1_ddot ..., tau_q1 ... (of the coordinates ``names``,
    default all; a closed chain's data hold its actuated ones)."""
    names = spec.coordinate_names if names is None else names
    return (list(names), [f"{c}_dot" for c in names], [f"{c}_ddot" for c in names], [f"tau_{c}" for c in names])


def data_files(paths: Sequence[str]) -> list[str]:
    """The CSV files named: each file as given, each directory's ``*.csv`` in name order."""
    files = []
    for path in paths:
        if os.path.isdir(path):
            found = sorted(os.path.join(path, name) for name in os.listdir(path) if name.endswith(".csv"))
            if not found:
                raise RobotspecError(f"{path}: a directory without .csv files")
            files += found
        else:
            files.append(path)
    if not files:
        raise RobotspecError("no data files given")
    return files


def _header(path: str) -> list[str]:
    try:
        with open(path, newline="", encoding="utf-8-sig") as handle:
            line = handle.readline()
    except (OSError, UnicodeDecodeError) as exc:
        raise RobotspecError(f"cannot read {path}: {getattr(exc, 'strerror', None) or exc}") from None
    try:
        rows = list(csv.reader([line]))
    except csv.Error as exc:
        raise RobotspecError(f"{path}: row 1: not a CSV header: {exc}") from None
    return [cell.strip() for cell in rows[0]] if rows else []


def _columns(path: str, spec: RobotSpec, need_tau: bool, names: Sequence[str] | None
             ) -> tuple[list[str], dict[str, int]]:
    """The needed column names and their positions in the header; errors for missing or repeated ones."""
    header = _header(path)
    q, qd, qdd, tau = sample_columns(spec, names)
    wanted = q + qd + qdd + (tau if need_tau else [])
    if not header:
        raise RobotspecError(f"{path}: empty file; expected a header row with {', '.join(q)}, ...")
    positions = {}
    counts = collections.Counter(header)
    for name in wanted + ["t"]:
        if counts[name] > 1:
            raise RobotspecError(f"{path}: row 1: column {name} appears twice")
    missing = [name for name in wanted if counts[name] == 0]
    if missing:
        raise RobotspecError(f"{path}: row 1: missing column{'s' if len(missing) > 1 else ''} "
                             f"{', '.join(missing)}; expected columns {', '.join(wanted)}")
    for k, name in enumerate(header):
        if name in counts and (name in wanted or name == "t") and name not in positions:
            positions[name] = k
    return wanted, positions


def _locate(path: str, positions: dict[str, int], width: int) -> None:
    """Raise the located error of the first bad cell (the line-by-line scan of the module docstring)."""
    with open(path, newline="", encoding="utf-8-sig") as handle:
        reader = csv.reader(handle)
        next(reader, None)
        for number, row in enumerate(reader, start=2):
            if not row:
                continue
            if len(row) != width:
                raise RobotspecError(f"{path}: row {number}: {len(row)} cells; the header has {width}")
            for name, column in positions.items():
                cell = row[column].strip()
                what = None
                if not cell:
                    what = "is empty"
                elif not NUMBER.fullmatch(cell):
                    what = f"is {cell!r}"
                elif not math.isfinite(float(cell)):
                    what = f"is {cell}, too large for a float"
                if what is not None:
                    raise RobotspecError(f"{path}: row {number}, column {column + 1} ({name}) {what}; expected a "
                                         "finite decimal number")
    raise RobotspecError(f"{path}: not a CSV file the reader can parse")


def read_chunks(path: str, spec: RobotSpec, need_tau: bool = True, block: int = BLOCK,
                coordinates: Sequence[str] | None = None) -> Iterator[Samples]:
    """The samples of DATA.csv, a block at a time (module docstring): the columns of ``coordinates`` (default
    every coordinate of ``spec``)."""
    import pyarrow as pa
    import pyarrow.csv as pacsv

    wanted, positions = _columns(path, spec, need_tau, coordinates)
    width = len(_header(path))
    names = list(positions)
    q, qd, qdd, tau = sample_columns(spec, coordinates)
    options = pacsv.ConvertOptions(column_types={name: pa.float64() for name in names}, include_columns=names,
                                   strings_can_be_null=False, quoted_strings_can_be_null=False,
                                   null_values=[""], true_values=[], false_values=[])
    try:
        reader = pacsv.open_csv(path, read_options=pacsv.ReadOptions(block_size=block),
                                parse_options=pacsv.ParseOptions(newlines_in_values=False,
                                                                 ignore_empty_lines=True),
                                convert_options=options)
    except (pa.ArrowInvalid, pa.ArrowNotImplementedError):
        _locate(path, positions, width)
    except OSError as exc:
        raise RobotspecError(f"cannot read {path}: {exc.strerror or exc}") from None
    row = 2
    while True:
        try:
            batch = reader.read_next_batch()
        except StopIteration:
            return
        except (pa.ArrowInvalid, pa.ArrowNotImplementedError):
            _locate(path, positions, width)
        columns = {name: batch.column(name).to_numpy(zero_copy_only=False).astype(float) for name in names}
        if not all(np.all(np.isfinite(columns[name])) for name in wanted):
            _locate(path, positions, width)
        stack = {name: columns[name] for name in names}

        def array(group):
            return np.column_stack([stack[name] for name in group]) if group else np.zeros((batch.num_rows, 0))

        yield Samples(path, array(q), array(qd), array(qdd), array(tau) if need_tau else None,
                      stack.get("t"), row)
        row += batch.num_rows


def read_samples(path: str, spec: RobotSpec, need_tau: bool = True) -> Samples:
    """All samples of DATA.csv in memory (the chunks of :func:`read_chunks` joined)."""
    chunks = list(read_chunks(path, spec, need_tau))
    n = spec.n
    if not chunks:
        empty = np.zeros((0, n))
        return Samples(path, empty, empty, empty, empty if need_tau else None, None)
    join = np.vstack
    return Samples(path, join([c.q for c in chunks]), join([c.qd for c in chunks]), join([c.qdd for c in chunks]),
                   join([c.tau for c in chunks]) if need_tau else None,
                   np.concatenate([c.time for c in chunks]) if chunks[0].time is not None else None)
