"""The kernel cache (robotspec.compile.kernel_cache): off when asked, never loading a file another
user could have written, a library named by its source, compiler and flags."""

from __future__ import annotations

import math
import os
import shutil
import sys

import pytest
import sympy

sys.path.insert(0, os.path.dirname(__file__))

from robotspec.compile import kernel_cache  # noqa: E402
from robotspec.compile.native import FLAGS, cached_scalar  # noqa: E402
from robotspec.compile.straightline import Program  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (cc): kernels run as Python")
X = sympy.Symbol("x")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv(kernel_cache.ENVIRONMENT, raising=False)
    return tmp_path / "robotspec" / "kernels"


def counted(factor, builds):
    def program():
        builds.append(factor)
        return Program((), {"y": sympy.ImmutableMatrix([[factor * sympy.sin(X)]])}), ["y"], (X,), {}
    return program


def files(folder):
    return sorted(p.name for p in folder.iterdir()) if folder.exists() else []


def test_the_cache_is_used_then_off_by_the_environment(cache, monkeypatch):
    builds = []
    cached_scalar("cache test", counted(2, builds))
    assert cached_scalar("cache test", counted(2, builds))([0.5])[0] == pytest.approx(2 * math.sin(0.5), rel=1e-15)
    assert builds == [2] and len(files(cache)) == 2   # the library and its entry
    for value in ("off", "0", "False"):
        monkeypatch.setenv(kernel_cache.ENVIRONMENT, value)
        kernel = cached_scalar("cache test 2", counted(3, builds))
        assert kernel.native and kernel([0.5])[0] == pytest.approx(3 * math.sin(0.5), rel=1e-15)
    assert builds == [2, 3, 3, 3] and len(files(cache)) == 2, "nothing read from or written to the cache"


def test_a_cache_writable_by_others_is_not_used(cache):
    builds = []
    cached_scalar("shared", counted(2, builds))
    os.chmod(cache, 0o777)
    try:
        kernel = cached_scalar("shared", counted(2, builds))
        assert builds == [2, 2] and kernel.native, "derived and compiled afresh, not loaded"
        os.chmod(cache, 0o700)
        os.chmod(cache.parent, 0o777)
        cached_scalar("shared", counted(2, builds))
        assert builds == [2, 2, 2]
    finally:
        os.chmod(cache, 0o700)
        os.chmod(cache.parent, 0o700)
    cached_scalar("shared", counted(2, builds))
    assert builds == [2, 2, 2], "private again: loaded"


def test_a_file_writable_by_others_or_a_link_is_not_loaded(cache, tmp_path):
    builds = []
    cached_scalar("planted", counted(2, builds))
    library = next(cache.glob("*.so"))
    entry = next(cache.glob("*.json"))
    os.chmod(library, 0o666)
    assert cached_scalar("planted", counted(2, builds))([0.5])[0] == pytest.approx(2 * math.sin(0.5), rel=1e-15)
    assert builds == [2, 2] and kernel_cache.trusted(str(library)), "rebuilt, and the rebuilt file replaced it"
    os.chmod(entry, 0o622)
    cached_scalar("planted", counted(2, builds))
    assert builds == [2, 2, 2]
    # a link planted in place of the library (to a library that computes something else) is not followed
    other = []
    cached_scalar("other", counted(5, other))
    target = tmp_path / "elsewhere.so"
    shutil.copy(next(p for p in cache.glob("*.so") if p != library), target)
    os.remove(library)
    os.symlink(target, library)
    assert cached_scalar("planted", counted(2, builds))([0.5])[0] == pytest.approx(2 * math.sin(0.5), rel=1e-15)
    assert builds == [2, 2, 2, 2] and not os.path.islink(library)


def test_a_library_is_named_by_its_source_compiler_and_flags(tmp_path):
    cc = shutil.which("cc")
    wrapper = tmp_path / "cc-wrapper"
    wrapper.write_text(f'#!/bin/sh\nexec {cc} "$@"\n')
    wrapper.chmod(0o755)
    source = "double f(double x) { return x; }\n"
    name = kernel_cache.library_name(source, cc, FLAGS)
    assert name == kernel_cache.library_name(source, cc, FLAGS)
    assert name != kernel_cache.library_name(source + " ", cc, FLAGS)
    assert name != kernel_cache.library_name(source, str(wrapper), FLAGS)
    assert name != kernel_cache.library_name(source, cc, (*FLAGS, "-ffast-math"))


def test_simulate_no_kernel_cache(cli, cache, write_spec, monkeypatch):
    """`simulate --no-kernel-cache` neither writes nor reads the cache (without it, the run fills it)."""
    from test_simulate import PENDULUM
    monkeypatch.setenv(kernel_cache.ENVIRONMENT, "on")   # restored after the test: the option sets it off
    spec = write_spec(PENDULUM.replace("m: 1.3", "m: 1.31"))   # a spec no other test compiled
    result = cli("simulate", spec, "--duration", "0.01", "--quiet", "--no-kernel-cache", "-f", "json")
    assert result.status == 0, result
    assert files(cache) == []
    monkeypatch.setenv(kernel_cache.ENVIRONMENT, "on")
    result = cli("simulate", spec, "--duration", "0.01", "--quiet", "-f", "json")
    assert result.status == 0, result
    assert any(name.endswith(".so") for name in files(cache))


@pytest.mark.skipif(os.getuid() != 0, reason="giving a file to another user (chown) needs root")
def test_a_file_owned_by_another_user_is_not_loaded(cache):
    builds = []
    cached_scalar("owned", counted(2, builds))
    library = next(cache.glob("*.so"))
    os.chown(library, 12345, -1)
    assert not kernel_cache.trusted(str(library))
    cached_scalar("owned", counted(2, builds))
    assert builds == [2, 2] and os.stat(library).st_uid == os.getuid(), "rebuilt, and the rebuilt file replaced it"
    os.chown(cache, 12345, -1)
    assert kernel_cache.directory() is None
    os.chown(cache, os.getuid(), -1)


def test_a_cache_root_others_can_write_is_used_only_when_sticky(tmp_path, monkeypatch):
    root = tmp_path / "shared"
    root.mkdir()
    monkeypatch.setenv("XDG_CACHE_HOME", str(root))
    monkeypatch.delenv(kernel_cache.ENVIRONMENT, raising=False)
    os.chmod(root, 0o777)
    assert kernel_cache.directory() is None
    os.chmod(root, 0o1777)
    assert kernel_cache.directory() == str(root / "robotspec" / "kernels")
