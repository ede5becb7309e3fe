"""Where compiled kernels are kept between runs, and when a kept file may be loaded.

A shared library that is loaded runs as the user, so the cache is used only when nobody
else can have written it:

- the directory ``$XDG_CACHE_HOME/robotspec/kernels`` (default ``~/.cache/...``) is created
  private (0700); it and ``robotspec/`` above it must be directories (not links) owned by the
  user and writable by nobody else, and the cache root above them not writable by others unless
  sticky (as /tmp is), or the cache is not used (kernels are compiled afresh into a private
  temporary directory, as with the cache off);
- each file is loaded only when it is a regular file (not a link) owned by the user and
  writable by nobody else (:func:`trusted`);
- a library's name is the SHA-256 of its C source, the compiler (its resolved path and the first
  line of its ``--version``) and the flags (:func:`library_name`), so a different compiler or
  flag never loads another's build.

``ROBOTSPEC_KERNEL_CACHE=off`` (or ``0``, ``no``, ``false``), or ``robotspec simulate
--no-kernel-cache`` (:func:`disable`), turns the cache off: nothing is read from it or written
to it, and each run compiles into its own private temporary directory.
"""

from __future__ import annotations

import functools
import hashlib
import os
import stat
import subprocess

ENVIRONMENT = "ROBOTSPEC_KERNEL_CACHE"
OFF = ("off", "0", "no", "false")


def disable() -> None:
    """Turn the cache off for the rest of this process (``--no-kernel-cache``): ROBOTSPEC_KERNEL_CACHE=off."""
    os.environ[ENVIRONMENT] = "off"


def enabled() -> bool:
    return os.environ.get(ENVIRONMENT, "").strip().lower() not in OFF


def _private(info: os.stat_result) -> bool:
    """Owned by this user and writable by nobody else."""
    return info.st_uid == os.getuid() and not info.st_mode & (stat.S_IWGRP | stat.S_IWOTH)


def trusted(path: str) -> bool:
    """``path`` is a regular file (not a symbolic link) owned by the user, writable by nobody else."""
    try:
        info = os.lstat(path)
    except OSError:
        return False
    return stat.S_ISREG(info.st_mode) and _private(info)


def directory() -> str | None:
    """The cache directory when it is enabled and private (module docstring), else None."""
    if not enabled():
        return None
    root = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    folder = os.path.join(root, "robotspec")
    kernels = os.path.join(folder, "kernels")
    try:
        os.makedirs(kernels, mode=0o700, exist_ok=True)
        for path in (folder, kernels):
            info = os.lstat(path)
            if not stat.S_ISDIR(info.st_mode) or not _private(info):
                return None
        above = os.stat(root)
        if above.st_mode & (stat.S_IWGRP | stat.S_IWOTH) and not above.st_mode & stat.S_ISVTX:
            return None   # others could rename robotspec/ away and put their own in its place
        return kernels
    except OSError:
        return None


@functools.lru_cache(maxsize=None)
def compiler_identity(compiler: str) -> str:
    """The compiler's resolved path and the first line of its ``--version``."""
    resolved = os.path.realpath(compiler)
    try:
        version = subprocess.run([compiler, "--version"], capture_output=True, text=True, timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        version = ""
    return resolved + "\n" + (version.splitlines()[0] if version else "")


def library_name(source: str, compiler: str, flags: tuple[str, ...]) -> str:
    """The cached library's file name: SHA-256 of the source, the compiler's identity and the flags."""
    digest = hashlib.sha256()
    for part in (compiler_identity(compiler), " ".join(flags), source):
        digest.update(part.encode() + b"\0")
    return digest.hexdigest()[:32] + ".so"
