"""Every file robotspec writes (``-o``, ``derive``, ``.rrd``, a C source and its header): whole or not at all.

A target path is refused (exit 2, nothing written) when it is empty, a
directory, a symbolic link or a special file (a FIFO, a device, a socket):
robotspec writes regular files only, and writes a stream only to stdout (no
``-o``). A file is written to a fresh temporary file in the target's folder
(created exclusively, never through a link), flushed and fsynced, then renamed
over the target, so a failure at any point leaves the old file as it was and no
partial file. Several files that belong together (a C source and its header,
the files of ``derive``) are all written to temporaries first and renamed only
when every one was written. A replaced file keeps its permission bits; a new
one gets the usual ``0666`` less the umask.
"""

from __future__ import annotations

import os
import secrets
import stat
from collections.abc import Mapping

from robotspec.spec.errors import RobotspecError, printable


def _refuse(path: str, reason: str) -> RobotspecError:
    return RobotspecError(printable(f"cannot write {path}: {reason}"))


def check_target(path: str) -> str:
    """``path`` when robotspec may write a regular file there; a RobotspecError saying why not otherwise."""
    if path == "":
        raise _refuse("''", "an empty path; name a file (or leave out -o to write to stdout)")
    if "\x00" in path:
        raise _refuse(path, "a path with a NUL character")
    try:
        status = os.lstat(path)
    except FileNotFoundError:
        status = None
    except OSError as exc:
        raise _refuse(path, exc.strerror or str(exc)) from None
    if status is not None:
        if stat.S_ISLNK(status.st_mode):
            raise _refuse(path, "it is a symbolic link; robotspec does not write through links (name the file itself)")
        if stat.S_ISDIR(status.st_mode):
            raise _refuse(path, "it is a directory; expected a file path")
        if not stat.S_ISREG(status.st_mode):
            raise _refuse(path, "it is not a regular file (a FIFO, device or socket); robotspec writes regular "
                                "files only (leave out -o to write to stdout)")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise _refuse(path, f"No such file or directory (the folder {folder} does not exist)")
    return path


def _temporary(path: str) -> str:
    """Create an empty temporary file next to ``path`` (exclusively, not following links); return its path."""
    folder, name = os.path.split(os.path.abspath(path))
    for _ in range(16):
        candidate = os.path.join(folder, f".{name}.{secrets.token_hex(6)}.tmp")
        try:
            os.close(os.open(candidate, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0), 0o666))
            return candidate
        except FileExistsError:
            continue
        except OSError as exc:
            raise _refuse(path, exc.strerror or str(exc)) from None
    raise _refuse(path, "no free temporary name in its folder")


def _finish(temporary: str, path: str) -> None:
    """fsync ``temporary`` and give it the mode of the file it replaces."""
    descriptor = os.open(temporary, os.O_RDWR | getattr(os, "O_NOFOLLOW", 0))
    try:
        try:
            old = os.lstat(path)
            if stat.S_ISREG(old.st_mode):
                os.fchmod(descriptor, stat.S_IMODE(old.st_mode))
        except FileNotFoundError:
            pass
        os.fsync(descriptor)
    finally:
        os.close(descriptor)


def _sync_folder(path: str) -> None:
    """fsync the folder of ``path`` so the rename is durable (best effort: not every system allows it)."""
    try:
        descriptor = os.open(os.path.dirname(os.path.abspath(path)), os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(descriptor)
    except OSError:
        pass
    finally:
        os.close(descriptor)


def _remove(paths) -> None:
    for temporary in paths:
        try:
            os.remove(temporary)
        except FileNotFoundError:
            pass


def _encoded(path: str, content: str | bytes) -> bytes:
    """``content`` as UTF-8 bytes; a lone surrogate (which no encoding can write) refused before any file is touched."""
    if isinstance(content, bytes):
        return content
    try:
        return content.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise _refuse(path, f"the result holds the lone surrogate U+{ord(content[exc.start]):04X}, which no file "
                            "encoding can write") from None


def write_files(files: Mapping[str, str | bytes]) -> None:
    """Write every ``{path: content}`` (text as UTF-8), all or none: each target checked, every
    temporary written and fsynced, then each renamed over its target."""
    for path in files:
        check_target(path)
    if len({os.path.abspath(path) for path in files}) != len(files):
        raise _refuse(", ".join(files), "two outputs name the same file")
    encoded = {path: _encoded(path, content) for path, content in files.items()}
    temporaries: dict[str, str] = {}
    try:
        for path, data in encoded.items():
            temporaries[path] = _temporary(path)
            try:
                with open(temporaries[path], "wb") as handle:
                    handle.write(data)
                _finish(temporaries[path], path)
            except OSError as exc:
                raise _refuse(path, exc.strerror or str(exc)) from None
        for path in files:
            check_target(path)  # nothing planted at the target meanwhile (the rename would replace a link, not follow it)
        for path, temporary in temporaries.items():
            try:
                os.replace(temporary, path)
            except OSError as exc:
                raise _refuse(path, exc.strerror or str(exc)) from None
            _sync_folder(path)
    finally:
        _remove(temporaries.values())


def write_file(path: str, content: str | bytes) -> None:
    """Write one file whole or not at all (:func:`write_files` of one)."""
    write_files({path: content})


class Staged:
    """A temporary path next to ``path`` for a writer that needs a file name (rerun's FileSink).

    Entering checks ``path`` and creates the temporary (so an unwritable path fails before any
    work); the body writes ``.partial``; :meth:`commit` fsyncs it and renames it over ``path``.
    Leaving without a commit (an error, or nothing to write) removes it::

        with Staged("arm.rrd") as stage:
            write_recording(stage.partial)
            stage.commit()
    """

    def __init__(self, path: str):
        self.path = path
        self.partial = ""

    def __enter__(self) -> Staged:
        check_target(self.path)
        self.partial = _temporary(self.path)
        return self

    def commit(self) -> None:
        try:
            _finish(self.partial, self.path)
            check_target(self.path)
            os.replace(self.partial, self.path)
        except OSError as exc:
            raise _refuse(self.path, exc.strerror or str(exc)) from None
        _sync_folder(self.path)

    def __exit__(self, *exc) -> None:
        _remove([self.partial])
