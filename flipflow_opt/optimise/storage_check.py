"""Damaged storage: a journal file torn in its last record, a journal or SQLite file damaged inside.

A journal file is a sequence of JSON records, one per line, each appended whole under the journal's lock.
A process killed in the middle of an append (``kill -9``, power loss, a full disk) leaves a **torn last
record**: bytes with no closing newline. Optuna's reader skips it, but the next append would be written
onto the partial line and make the file unreadable for good. So before anything is written, under the
journal's own lock (no live writer can be mid-append then), :class:`CheckedJournalFileBackend`

* repairs a torn last record: it keeps a byte-identical copy of the file beside it
  (``NAME.torn-<UTC time>``), cuts the partial record off (it was never a complete record, so no reader has
  seen it and no completed trial is in it) and logs a warning naming both files and the byte offset;
* refuses a file with a record that is not JSON before its end (damage that is not an interrupted append),
  with one line naming the file, the byte offset and the line, and leaves it untouched.

A damaged SQLite file is refused the same way, from ``PRAGMA quick_check`` on a read-only connection.
Recovery by hand is described in ``docs/optimise.md`` ("Damaged storage").
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import json
import logging
import os
import shutil
import sqlite3
from pathlib import Path

from optuna.storages.journal import JournalFileBackend, JournalFileSymlinkLock

log = logging.getLogger(__name__)


class StorageDamaged(ValueError):
    """A storage file that cannot be used as it is (the message names the file and the place)."""


def scan_journal(path: str | Path) -> tuple[int | None, tuple[int, int, str] | None]:
    """``(torn, damage)`` of a journal file: ``torn`` is the byte offset of a last record without its closing
    newline (None if the file ends cleanly), ``damage`` is ``(byte offset, line number, reason)`` of the first
    complete record that is not a JSON object (None if there is none)."""
    data = Path(path).read_bytes()
    offset, line_no = 0, 0
    while offset < len(data):
        end = data.find(b"\n", offset)
        line_no += 1
        if end < 0:
            return offset, None
        try:
            record = json.loads(data[offset:end])
            if not isinstance(record, dict):
                raise ValueError("not a JSON object")
        except (ValueError, UnicodeDecodeError) as err:
            return None, (offset, line_no, f"{type(err).__name__}: {err}")
        offset = end + 1
    return None, None


def repair_torn_journal(path: str | Path, offset: int) -> Path:
    """Keep a byte-identical copy of the journal beside it, then cut it at ``offset`` (its torn last record);
    returns the copy's path. Call with the journal's lock held."""
    path = Path(path)
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y%m%dT%H%M%S%fZ")
    backup = path.with_name(f"{path.name}.torn-{stamp}")
    shutil.copy2(path, backup)
    with open(path, "r+b") as fh:
        fh.truncate(offset)
        fh.flush()
        os.fsync(fh.fileno())
    log.warning("%s: its last record was torn at byte %d (an interrupted write); repaired by removing the "
                "partial record; the file as it was is kept as %s", path, offset, backup)
    return backup


def check_journal(path: str | Path) -> Path | None:
    """Repair a torn last record or raise :class:`StorageDamaged` (call with the journal's lock held); returns
    the backup's path when it repaired the file."""
    torn, damage = scan_journal(path)
    if damage is not None:
        off, line, why = damage
        raise StorageDamaged(f"{path}: damaged journal record at byte offset {off} (line {line}): {why}; the file is "
                             "left untouched (see docs/optimise.md, 'Damaged storage')")
    if torn is not None:
        return repair_torn_journal(path, torn)
    return None


class CheckedJournalFileBackend(JournalFileBackend):
    """Optuna's journal file backend that checks the file under the journal's lock when it is opened and
    before every append (a process killed mid-append elsewhere leaves a torn record the next append must
    not extend)."""

    def __init__(self, file_path: str):
        self._path = Path(file_path)
        self._journal_lock = JournalFileSymlinkLock(str(file_path))
        super().__init__(str(file_path), lock_obj=self._journal_lock)
        with self._locked():
            check_journal(self._path)

    @contextlib.contextmanager
    def _locked(self):
        self._journal_lock.acquire()
        try:
            yield
        finally:
            self._journal_lock.release()

    def _tail_is_torn(self) -> bool:
        size = self._path.stat().st_size
        if size == 0:
            return False
        with open(self._path, "rb") as fh:
            fh.seek(size - 1)
            return fh.read(1) != b"\n"

    def append_logs(self, logs) -> None:
        text = "\n".join(json.dumps(rec, separators=(",", ":")) for rec in logs) + "\n"
        with self._locked():
            if self._tail_is_torn():
                check_journal(self._path)
            with open(self._path, "ab") as fh:
                fh.write(text.encode("utf-8"))
                fh.flush()
                os.fsync(fh.fileno())


def sqlite_path(url: str) -> Path | None:
    """The file of a ``sqlite:///FILE`` URL (None for other URLs and in-memory databases)."""
    if not url.startswith("sqlite:///") or url.startswith("sqlite:///:memory:"):
        return None
    return Path(url.removeprefix("sqlite:///").split("?", 1)[0])


def check_sqlite(url: str) -> None:
    """Refuse a damaged SQLite file (``PRAGMA quick_check`` on a read-only connection) with one line naming
    it; a missing or empty file is fine (it will be created)."""
    path = sqlite_path(url)
    if path is None or not path.is_file() or path.stat().st_size == 0:
        return
    try:
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=30)
        try:
            rows = con.execute("PRAGMA quick_check(3)").fetchall()  # the first three problems at most
        finally:
            con.close()
    except sqlite3.DatabaseError as err:
        raise StorageDamaged(f"{path}: damaged SQLite file ({err}); it is left untouched "
                             "(see docs/optimise.md, 'Damaged storage')") from None
    result = "; ".join(" ".join(str(r[0]).split()) for r in rows[:3])
    if result != "ok":
        raise StorageDamaged(f"{path}: damaged SQLite file (quick_check: {result}); it is left untouched "
                             "(see docs/optimise.md, 'Damaged storage')")


__all__ = ["CheckedJournalFileBackend", "StorageDamaged", "check_journal", "check_sqlite", "repair_torn_journal",
           "scan_journal", "sqlite_path"]
