"""The data replayed pass after pass, for the methods that iterate over the samples (irls, iv).

The least-squares fits need one pass (robotspec.identify.fit's accumulator); iteratively
reweighted least squares and IDIM-IV revisit every sample once per iteration. A
:class:`Passes` yields the chunks (robotspec.identify.data.Samples) with the measured
base regressor Yb of each; the chunks and their Yb are kept in memory while they total
under ``CACHE_BYTES``, beyond that every pass reads the files and evaluates Yb again,
so memory stays bounded by the cache and one chunk.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator

import numpy as np

from robotspec.identify.data import Samples

CACHE_BYTES = 256 << 20
"""Chunks and their regressor kept for the next pass up to this many bytes (256 MiB)."""


class Passes:
    """Replays ``chunks()`` (an iterable of Samples, fresh on each call) with Yb from ``kernel`` (module docstring)."""

    def __init__(self, kernel, chunks: Callable[[], Iterable[Samples]]):
        self.kernel = kernel
        self.chunks = chunks
        self._kept: list[tuple[Samples, np.ndarray]] | None = None

    def __iter__(self) -> Iterator[tuple[Samples, np.ndarray]]:
        if self._kept is not None:
            yield from self._kept
            return
        kept, size = [], 0
        for chunk in self.chunks():
            if chunk.count == 0:
                continue
            Yb = self.kernel(chunk.rows())["Yb"]
            size += Yb.nbytes + 4 * chunk.q.nbytes
            kept = kept if kept is not None and size <= CACHE_BYTES else None
            if kept is not None:
                kept.append((chunk, Yb))
            yield chunk, Yb
        self._kept = kept
