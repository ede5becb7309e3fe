"""One BLAS thread for the tall, narrow products of identification (a measured choice, bench/README.md).

The chunked QR and Gram products of robotspec.identify.fit are memory bound: OpenBLAS's
threads add little on an idle machine and cost far more on a loaded one (the QR of a
12,000 x 45 block: 0.014 s of CPU with one thread, 0.26 s with its default threads on
a 2-core machine at load 7). :func:`single_thread` sets numpy's bundled OpenBLAS
(``numpy.libs/libscipy_openblas*``, its ``*_set_num_threads*`` entry point) to one
thread for the block and restores the previous count; with another BLAS, or when the
entry point is not there, it changes nothing.
"""

from __future__ import annotations

import contextlib
import ctypes
import glob
import os

_CONTROLS: list | None = None


def thread_controls() -> list:
    """[(set, get)] of the OpenBLAS libraries numpy loaded (found once)."""
    global _CONTROLS
    if _CONTROLS is None:
        import numpy
        _CONTROLS = []
        folder = os.path.join(os.path.dirname(os.path.dirname(numpy.__file__)), "numpy.libs")
        for path in sorted(glob.glob(os.path.join(folder, "libscipy_openblas*.so*"))):
            try:
                library = ctypes.CDLL(path)
            except OSError:
                continue
            for suffix in ("64_", ""):
                setter = getattr(library, f"scipy_openblas_set_num_threads{suffix}", None)
                getter = getattr(library, f"scipy_openblas_get_num_threads{suffix}", None)
                if setter is not None and getter is not None:
                    setter.argtypes, setter.restype = [ctypes.c_int], None
                    getter.argtypes, getter.restype = [], ctypes.c_int
                    _CONTROLS.append((setter, getter))
                    break
    return _CONTROLS


@contextlib.contextmanager
def single_thread():
    """BLAS on one thread inside the block (module docstring)."""
    controls = thread_controls()
    before = [getter() for _, getter in controls]
    for setter, _ in controls:
        setter(1)
    try:
        yield
    finally:
        for (setter, _), count in zip(controls, before):
            setter(count)
