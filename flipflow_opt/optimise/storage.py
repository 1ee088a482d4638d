"""Where a study lives: opening a storage (journal file, SQLite, PostgreSQL) with its checks, the lock around
"count, ask" and study creation (a file lock beside a local file, a PostgreSQL advisory lock), study names.
Heartbeats and which running trials are stale: :mod:`flipflow_opt.optimise.liveness`."""

from __future__ import annotations

import fcntl
import warnings
from pathlib import Path

import optuna
from sqlalchemy.exc import SQLAlchemyError

from flipflow_opt._validation import ParameterError
from flipflow_opt.optimise.distributed import AdvisoryLock, is_postgres, redact_url
from flipflow_opt.optimise.storage_check import CheckedJournalFileBackend, StorageDamaged, check_sqlite

DEFAULT_HEARTBEAT_S = 10


def open_storage(url: str, *, heartbeat_s: int = DEFAULT_HEARTBEAT_S):
    """Optuna storage from a URL: ``journal:PATH`` (default kind, safe for local processes; checked for a torn
    or damaged record first, see :mod:`flipflow_opt.optimise.storage_check`) or any RDB URL (``sqlite:///…``,
    checked with ``PRAGMA quick_check``; ``postgresql://user:password@host/db``; heartbeat every
    ``heartbeat_s`` seconds, grace period three beats). Raises :class:`StorageDamaged` for a damaged file and
    ParameterError naming the storage (password hidden) when it cannot be opened."""
    try:
        if url.startswith("journal:"):
            from optuna.storages import JournalStorage

            path = Path(url.removeprefix("journal:"))
            path.parent.mkdir(parents=True, exist_ok=True)
            return JournalStorage(CheckedJournalFileBackend(str(path)))
        check_sqlite(url)
        # processes opening a new database create its tables once: under the study-independent schema lock
        lock = ask_lock(url, "__schema__", lock_file(url, "__schema__", None))
        engine = ({"engine_kwargs": {"connect_args": {"connect_timeout": 10}, "pool_pre_ping": True}}
                  if is_postgres(url) else {})
        try:
            with lock, warnings.catch_warnings():
                warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)  # the heartbeat arguments
                return optuna.storages.RDBStorage(url, heartbeat_interval=int(heartbeat_s),
                                                  grace_period=3 * int(heartbeat_s), **engine)
        finally:
            lock.close()
    except StorageDamaged:
        raise
    except (SQLAlchemyError, OSError, ValueError, ImportError, RuntimeError) as err:  # a storage that cannot open
        reason = redact_url(str(err).strip().splitlines()[0] if str(err).strip() else "")
        raise ParameterError("storage", redact_url(url),
                             f"a storage that can be opened ({type(err).__name__}: {reason})") from None


def uses_heartbeat(url: str) -> bool:
    """Whether the storage of ``url`` is an RDB with Optuna's heartbeat table (a journal file beats through
    a trial attribute instead: :mod:`flipflow_opt.optimise.liveness`)."""
    return not url.startswith("journal:")


class FileLock:
    """An exclusive ``flock`` on a local file (context manager, reusable); a no-op for ``path = None``."""

    def __init__(self, path: Path | None):
        self._path = path
        self._fh = None

    def __enter__(self):
        if self._path is not None:
            self._fh = open(self._path, "a+")
            fcntl.flock(self._fh, fcntl.LOCK_EX)
        return self

    def __exit__(self, *exc):
        if self._fh is not None:
            fh, self._fh = self._fh, None
            fcntl.flock(fh, fcntl.LOCK_UN)
            fh.close()
        return False

    def close(self) -> None:
        pass


def lock_file(storage_url: str, study_name: str, default: str | Path | None = None) -> str | None:
    """The local lock file of a study, shared by every process on the machine whatever its working directory:
    beside the database of a ``sqlite:///`` URL, beside the journal file of a ``journal:`` URL; None for
    PostgreSQL (an advisory lock), else ``default``."""
    if is_postgres(storage_url):
        return None
    if storage_url.startswith("sqlite:///") and storage_url != "sqlite:///:memory:":
        return f"{storage_url.removeprefix('sqlite:///').split('?', 1)[0]}.{study_name}.lock"
    if storage_url.startswith("journal:"):
        return f"{storage_url.removeprefix('journal:')}.ask.lock"
    return str(default) if default is not None else None


def ask_lock(storage_url: str, study_name: str, lock_path: str | None):
    """The lock around "count, ask" (and study creation): a PostgreSQL advisory lock, else a local file lock."""
    if is_postgres(storage_url):
        return AdvisoryLock(storage_url, study_name)
    return FileLock(Path(lock_path) if lock_path else None)


def study_names(storage) -> list[str]:
    """The names of the studies a storage holds."""
    return list(optuna.get_all_study_names(storage))


__all__ = ["DEFAULT_HEARTBEAT_S", "FileLock", "StorageDamaged", "ask_lock", "lock_file", "open_storage", "study_names",
           "uses_heartbeat"]
