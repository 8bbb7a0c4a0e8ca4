"""Where aselin writes (aselin.outputs), called directly: what each check accepts and refuses, and
that a write is whole or nothing. The command line's use of them is in tests/cli/test_robustness.py."""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import time

import pytest

from aselin.errors import InputError
from aselin.outputs import (
    REPORT_MARKER,
    catch_interrupts,
    check_csv_target,
    check_report_dir,
    write_csv,
    write_report_dir,
)

CSV = "t_s,z_tip_m,theta_tip_rad,beta_rad\n0,0,0,0\n"


def _fill(text: str):
    def fill(folder):
        (folder / "index.html").write_text(text, encoding="utf-8")

    return fill


def _report(folder, text="old"):
    folder.mkdir()
    (folder / REPORT_MARKER).write_text("aselin report: ...\n", encoding="utf-8")
    (folder / "index.html").write_text(text, encoding="utf-8")


# --- the report directory ---------------------------------------------------------------------


def test_a_new_empty_or_earlier_report_directory_is_accepted_and_nothing_is_created(tmp_path):
    new = tmp_path / "a" / "b"
    assert check_report_dir(new) == new.resolve() and not (tmp_path / "a").exists()
    (tmp_path / "empty").mkdir()
    assert check_report_dir(tmp_path / "empty") == (tmp_path / "empty").resolve()
    _report(tmp_path / "earlier")
    assert check_report_dir(tmp_path / "earlier") == (tmp_path / "earlier").resolve()


@pytest.mark.parametrize(
    ("make", "needle"),
    [
        (lambda p: p.write_text("x", encoding="utf-8"), "which is not a directory"),
        (lambda p: (p.mkdir(), (p / "notes.txt").write_text("mine", encoding="utf-8")), "holds no aselin report"),
        (lambda p: (p.mkdir(), (p / REPORT_MARKER).write_text("mine", encoding="utf-8")), "holds no aselin report"),
        (lambda p: (p.mkdir(), (p / REPORT_MARKER).mkdir()), "holds no aselin report"),
    ],
    ids=["a file", "a foreign folder", "a foreign marker", "a marker folder"],
)
def test_a_report_directory_that_could_hold_what_aselin_did_not_write_is_refused(tmp_path, make, needle):
    out = tmp_path / "out"
    make(out)
    before = sorted(p.name for p in tmp_path.rglob("*"))
    with pytest.raises(InputError, match=needle) as caught:
        check_report_dir(out)
    assert caught.value.key == "out" and "\n" not in str(caught.value)
    assert sorted(p.name for p in tmp_path.rglob("*")) == before


def test_a_symlink_stands_for_the_folder_it_names(tmp_path):
    (tmp_path / "real").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "real")
    assert check_report_dir(tmp_path / "link") == (tmp_path / "real").resolve()
    (tmp_path / "real" / "notes.txt").write_text("mine", encoding="utf-8")
    with pytest.raises(InputError, match="holds no aselin report"):
        check_report_dir(tmp_path / "link")


def test_a_report_directory_may_not_hold_an_input(tmp_path):
    design = tmp_path / "sub" / "d.toml"
    design.parent.mkdir()
    design.write_text("", encoding="utf-8")
    for out in (tmp_path, tmp_path / "sub", design):
        with pytest.raises(InputError, match="holds the input"):
            check_report_dir(out, [None, design])
    assert check_report_dir(tmp_path / "other", [design]) == (tmp_path / "other").resolve()


def test_a_report_under_a_file_is_refused_by_the_given_key(tmp_path):
    (tmp_path / "file").write_text("x", encoding="utf-8")
    with pytest.raises(InputError, match=r"cannot create .* is not a directory") as caught:
        check_report_dir(tmp_path / "file" / "sub" / "r", key="compare")
    assert caught.value.key == "compare"


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write in any folder")
def test_a_report_in_a_folder_without_write_permission_is_refused(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        with pytest.raises(InputError, match="permission denied"):
            check_report_dir(locked / "r")
    finally:
        locked.chmod(stat.S_IRWXU)


def test_a_report_replaces_the_earlier_one_whole(tmp_path):
    out = tmp_path / "r"
    _report(out)
    (out / "stale.svg").write_text("<svg/>", encoding="utf-8")
    assert write_report_dir(out, _fill("new")) == out.resolve()
    assert sorted(p.name for p in out.iterdir()) == [REPORT_MARKER, "index.html"]
    assert (out / "index.html").read_text(encoding="utf-8") == "new"
    assert (out / REPORT_MARKER).read_text(encoding="utf-8").startswith("aselin report")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


@pytest.mark.parametrize("error", [RuntimeError("boom"), KeyboardInterrupt()])
def test_a_report_that_fails_while_written_leaves_the_earlier_one(tmp_path, error):
    out = tmp_path / "r"
    _report(out)

    def fail(folder):
        (folder / "index.html").write_text("half", encoding="utf-8")
        raise error

    with pytest.raises(type(error)):
        write_report_dir(out, fail)
    assert (out / "index.html").read_text(encoding="utf-8") == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


def test_a_ctrl_c_that_a_library_swallowed_still_stops_the_report_and_the_csv(tmp_path, monkeypatch):
    """The console script's handler (catch_interrupts) remembers a SIGINT whose KeyboardInterrupt
    some library caught and dropped: neither the report nor the CSV is put in place."""
    monkeypatch.setattr("aselin.outputs._INTERRUPTS", [])
    previous = signal.getsignal(signal.SIGINT)
    try:
        catch_interrupts()

        def swallowing(folder):
            try:  # a library's bare except around a computation hit by Ctrl-C
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(0.2)  # Python runs the handler here, in the main thread
            except BaseException:  # what such a library does
                pass
            (folder / "index.html").write_text("new", encoding="utf-8")

        out = tmp_path / "r"
        _report(out)
        with pytest.raises(KeyboardInterrupt):
            write_report_dir(out, swallowing)
        assert (out / "index.html").read_text(encoding="utf-8") == "old"
        with pytest.raises(KeyboardInterrupt):
            write_csv(tmp_path / "h.csv", CSV)
        assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]
        # ... and one held over an IPOPT solve (aselin.analysis.loops) is remembered as well
        from aselin.analysis.loops import _interrupt_afterwards

        def held() -> None:
            with _interrupt_afterwards():
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(0.2)

        monkeypatch.setattr("aselin.outputs._INTERRUPTS", [])
        with pytest.raises(KeyboardInterrupt):
            held()
        with pytest.raises(KeyboardInterrupt):
            write_csv(tmp_path / "h.csv", CSV)
    finally:
        signal.signal(signal.SIGINT, previous)


def test_a_refused_report_runs_nothing_and_creates_nothing(tmp_path):
    (tmp_path / "notes.txt").write_text("mine", encoding="utf-8")
    calls = []
    with pytest.raises(InputError):
        write_report_dir(tmp_path, calls.append)
    assert calls == [] and [p.name for p in tmp_path.iterdir()] == ["notes.txt"]


def test_the_debris_of_a_killed_run_is_removed_and_a_live_or_foreign_one_kept(tmp_path):
    """A temporary sibling marked by a process that is gone (or marked complete) is removed by the
    next run; one marked by a live process, or without aselin's marker, is left alone."""
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], check=True, capture_output=True, text=True
    )
    siblings = {
        ".r.dead.tmp": f"aselin report being written by process {int(dead.stdout)}\n",
        ".r.done.old": "aselin report: ...\n",
        ".r.live.tmp": f"aselin report being written by process {os.getpid()}\n",
        ".r.foreign.tmp": None,
        ".r.mine.tmp": "not aselin's\n",
    }
    for name, marker in siblings.items():
        (tmp_path / name).mkdir()
        (tmp_path / name / "kept.txt").write_text("x", encoding="utf-8")
        if marker is not None:
            (tmp_path / name / REPORT_MARKER).write_text(marker, encoding="utf-8")
    (tmp_path / ".r.empty.tmp").mkdir()  # killed between creating and marking it
    write_report_dir(tmp_path / "r", _fill("new"))
    assert sorted(p.name for p in tmp_path.iterdir()) == [".r.foreign.tmp", ".r.live.tmp", ".r.mine.tmp", "r"]


# --- the CSV file -----------------------------------------------------------------------------


def test_a_new_or_aselin_csv_is_accepted(tmp_path):
    assert check_csv_target(tmp_path / "new.csv") == (tmp_path / "new.csv").resolve()
    (tmp_path / "old.csv").write_text(CSV.replace("t_s,", "t_s,w_gust_m_per_s,"), encoding="utf-8")
    assert check_csv_target(tmp_path / "old.csv") == (tmp_path / "old.csv").resolve()


@pytest.mark.parametrize(
    ("make", "needle"),
    [
        (lambda p: p.mkdir(), "which is a directory"),
        (os.mkfifo, "not a regular file"),
        (lambda p: p.write_text("a,b\n1,2\n", encoding="utf-8"), "not an aselin CSV"),
        (lambda p: p.write_bytes(b"\xff\xfe t_s"), "not an aselin CSV"),
        (lambda p: p.write_text("", encoding="utf-8"), "not an aselin CSV"),
    ],
    ids=["a folder", "a pipe", "a foreign CSV", "not UTF-8", "an empty file"],
)
def test_a_csv_target_aselin_did_not_write_is_refused_untouched(tmp_path, make, needle):
    target = tmp_path / "x.csv"
    make(target)
    before = target.read_bytes() if target.is_file() else None
    with pytest.raises(InputError, match=needle) as caught:
        check_csv_target(target, key="csv")
    assert caught.value.key == "csv"
    assert (target.read_bytes() if target.is_file() else None) == before


def test_a_csv_may_not_be_an_input_nor_in_a_missing_folder(tmp_path):
    design = tmp_path / "d.toml"
    design.write_text(CSV, encoding="utf-8")  # even one whose text would pass for a history
    with pytest.raises(InputError, match="which is the input"):
        check_csv_target(design, [None, design])
    with pytest.raises(InputError, match="no directory"):
        check_csv_target(tmp_path / "no" / "x.csv")


def test_a_csv_is_written_whole_with_the_usual_permissions(tmp_path):
    target = tmp_path / ("h" * 250 + ".csv")  # the longest name a file may have: its temporary still fits
    umask = os.umask(0o022)
    try:
        assert write_csv(target, CSV) == target.resolve()
    finally:
        os.umask(umask)
    assert target.read_text(encoding="utf-8") == CSV
    assert stat.S_IMODE(target.stat().st_mode) == 0o644
    assert sorted(p.name for p in tmp_path.iterdir()) == [target.name]


def test_write_csv_writes_only_aselin_histories(tmp_path):
    with pytest.raises(AssertionError):
        write_csv(tmp_path / "x.csv", "a,b\n1,2\n")
    assert list(tmp_path.iterdir()) == []
