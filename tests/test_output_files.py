"""Every file a command writes is written whole or not at all (robotspec.spec.output), through real processes.

A symbolic link or a special file at the target is refused and left as it was;
a write that fails (the file size limit of the process, a result no encoding
can hold) leaves the existing file intact and no temporary behind; a C source
and its header are written together or not at all; ``derive`` writes no
temporary a planted link could redirect.
"""

from __future__ import annotations

import os
import resource
import signal
import stat

import pytest

from real_process import ENCODINGS, ROOT, robotspec, two_link

PLANAR = ROOT / "specs" / "planar-2r.yaml"


def _listing(folder) -> list[str]:
    return sorted(os.listdir(folder))


@pytest.mark.parametrize("encoding", ENCODINGS, ids=["locale", "ascii"])
def test_a_link_at_the_target_is_refused_and_its_target_kept(tmp_path, encoding):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    arm = two_link(tmp_path)
    commands = {
        "fk.json": ["fk", arm, "-f", "json"],
        "out.urdf": ["convert", arm],
        "trajectory.csv": ["excite", arm, "--samples", "20", "--iterations", "1", "--harmonics", "1"],
        "sweep.rrd": ["sweep", arm, "--samples", "3", "-q"],
    }
    for name, command in commands.items():
        (tmp_path / name).symlink_to(victim)
        done = robotspec(*command, "-o", tmp_path / name, encoding=encoding, cwd=tmp_path)
        assert done.returncode == 2, (name, done.stderr)
        assert "symbolic link" in done.stderr and "Traceback" not in done.stderr
        assert (tmp_path / name).is_symlink() and victim.read_text() == "precious\n"
    assert _listing(tmp_path) == sorted([*commands, "victim.txt", "two-link.yaml"])


@pytest.mark.parametrize("encoding", ENCODINGS, ids=["locale", "ascii"])
def test_a_fifo_or_a_device_is_refused_and_stays_what_it_was(tmp_path, encoding):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    arm = two_link(tmp_path)
    for command in (["sweep", arm, "--samples", "3", "-q"], ["fk", arm]):
        done = robotspec(*command, "-o", fifo, encoding=encoding, cwd=tmp_path)
        assert done.returncode == 2 and "not a regular file" in done.stderr, done.stderr
        assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    done = robotspec("fk", PLANAR, "-o", os.devnull, encoding=encoding, cwd=tmp_path)
    assert done.returncode == 2 and "not a regular file" in done.stderr
    assert stat.S_ISCHR(os.lstat(os.devnull).st_mode)
    assert _listing(tmp_path) == ["pipe", "two-link.yaml"]


@pytest.mark.parametrize("encoding", ENCODINGS, ids=["locale", "ascii"])
def test_c_source_and_header_are_written_together_or_not_at_all(tmp_path, encoding):
    empty = robotspec("codegen", PLANAR, "--lang", "c", "-o", "", encoding=encoding, cwd=tmp_path)
    assert empty.returncode == 2 and "empty path" in empty.stderr
    assert _listing(tmp_path) == []  # no .h written before the failure
    victim = tmp_path / "victim.h"
    victim.write_text("keep\n")
    (tmp_path / "arm.h").symlink_to(victim)
    linked = robotspec("codegen", PLANAR, "--lang", "c", "-o", tmp_path / "arm.c", encoding=encoding, cwd=tmp_path)
    assert linked.returncode == 2 and "symbolic link" in linked.stderr
    assert not (tmp_path / "arm.c").exists() and victim.read_text() == "keep\n"
    (tmp_path / "arm.h").unlink()
    done = robotspec("codegen", PLANAR, "--lang", "c", "-o", tmp_path / "arm.c", encoding=encoding, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert '#include "arm.h"' in (tmp_path / "arm.c").read_text() and "planar_2r_fk" in (tmp_path / "arm.h").read_text()
    assert _listing(tmp_path) == ["arm.c", "arm.h", "victim.h"]


def _file_size_limit(limit: int):
    def apply():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails with EFBIG instead of killing
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


@pytest.mark.parametrize("encoding", ENCODINGS, ids=["locale", "ascii"])
def test_a_failed_write_keeps_the_existing_file_and_leaves_no_partial_one(tmp_path, encoding):
    existing = tmp_path / "fk.json"
    existing.write_text("the old result\n")
    os.chmod(existing, 0o640)
    done = robotspec("fk", PLANAR, "-f", "json", "-o", existing, encoding=encoding, cwd=tmp_path,
                     preexec_fn=_file_size_limit(200))
    assert done.returncode == 2 and "cannot write" in done.stderr and "Traceback" not in done.stderr, done.stderr
    assert existing.read_text() == "the old result\n"
    assert _listing(tmp_path) == ["fk.json"]
    done = robotspec("fk", PLANAR, "-f", "json", "-o", existing, encoding=encoding, cwd=tmp_path)
    assert done.returncode == 0 and '"command": "fk"' in existing.read_text()
    assert stat.S_IMODE(os.stat(existing).st_mode) == 0o640  # a replaced file keeps its permissions
    assert _listing(tmp_path) == ["fk.json"]


@pytest.mark.parametrize("encoding", ENCODINGS, ids=["locale", "ascii"])
def test_a_result_no_encoding_can_hold_leaves_the_existing_file(tmp_path, encoding):
    spec = tmp_path / "lone.yaml"
    spec.write_text('robotspec: 1\nname: "r\\ud800"\nconvention: standard\nlinks:\n  - {joint: revolute, a: 1, mass: 1}\n')
    existing = tmp_path / "lone.urdf"
    existing.write_text("<robot/>\n")
    for command in (["convert", spec], ["info", spec]):
        done = robotspec(*command, "-o", existing, encoding=encoding, cwd=tmp_path)
        assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
        assert existing.read_text() == "<robot/>\n"
    assert _listing(tmp_path) == ["lone.urdf", "lone.yaml"]


@pytest.mark.parametrize("encoding", ENCODINGS, ids=["locale", "ascii"])
def test_derive_writes_no_temporary_a_planted_link_can_redirect(tmp_path, encoding):
    out = tmp_path / "derived"
    out.mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    (out / "planar-2r.fk.json.tmp").symlink_to(victim)
    done = robotspec("derive", PLANAR, "-o", out, encoding=encoding, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert victim.read_text() == "precious\n"
    assert len([name for name in os.listdir(out) if not name.endswith(".tmp")]) == 8
    (out / "planar-2r.singular.md").unlink()
    (out / "planar-2r.singular.md").symlink_to(victim)
    before = {name: (out / name).read_bytes() for name in os.listdir(out) if not (out / name).is_symlink()}
    (out / "planar-2r.fk.json").write_text("{}")
    before["planar-2r.fk.json"] = b"{}"
    refused = robotspec("derive", PLANAR, "-o", out, encoding=encoding, cwd=tmp_path)
    assert refused.returncode == 2 and "symbolic link" in refused.stderr
    after = {name: (out / name).read_bytes() for name in os.listdir(out) if not (out / name).is_symlink()}
    assert after == before and victim.read_text() == "precious\n"  # all the files or none


def test_a_target_is_refused_before_the_spec_is_read(tmp_path, cli):
    """Each file a command writes (-o, --summary) is checked before any work: the spec named here does not
    exist, so a refusal of the target shows that nothing was read, derived or simulated first."""
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    (tmp_path / "link").symlink_to(victim)
    missing = tmp_path / "no-such-spec.yaml"
    for command in (["fk", missing, "-o"], ["sweep", missing, "-q", "-o"], ["simulate", missing, "--summary"],
                    ["excite", missing, "-o"], ["codegen", missing, "-o"], ["convert", missing, "-o"]):
        result = cli(*command, tmp_path / "link")
        assert result.status == 2 and "symbolic link" in result.stderr and "no-such-spec" not in result.stderr, \
            (command, result.stderr)
    assert victim.read_text() == "precious\n"
