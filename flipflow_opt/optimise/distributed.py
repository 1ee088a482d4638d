"""Many processes on many machines on one study: an RDB storage (PostgreSQL) with heartbeats.

* **Exact budget.** Each worker takes a PostgreSQL advisory lock (one per study name) around "fail the
  stale trials, count, ask": no two workers can both see room for the last trial, so the finished trials
  never exceed the budget (Optuna's ``MaxTrialsCallback`` counts without a lock and can overshoot). The
  lock belongs to the worker's database session, so a killed worker releases it with its connection.
* **Killed workers.** A running trial records a heartbeat every ``heartbeat_s`` seconds from a thread;
  a trial whose heartbeat is older than the grace period (3 × the interval), or whose process on the same
  machine is gone, is failed as stale (user attributes ``stale = True``, ``stale_reason``) by the next
  worker that takes the lock, and does not count (:mod:`flipflow_opt.optimise.liveness`). While the
  budget is taken by running trials a worker waits rather than leaves, so a stale trial's slot is
  refilled.
* **Provenance.** Every trial records the worker (``host:pid``), its owner process and the seed of the
  process that asked it.

Other RDB back ends (SQLite) use the same rules with the local file lock instead.
"""

from __future__ import annotations

import hashlib
import os
import re
import socket


def redact_url(url: str) -> str:
    """``url`` with its password replaced by ``***`` (for messages, reports and provenance): the password of
    the authority part (it may contain ``/``, ``:`` or ``?``) and any ``password=`` query parameter."""
    text = str(url)
    text = re.sub(r"(?i)([?&;]password=)[^&;\s]*", r"\1***", text)
    return re.sub(r"(://[^/@:\s]*:)\S*@", r"\1***@", text)


def redact_config(data: dict) -> dict:
    """Config data (``model_dump(mode="json")``) with the password of ``storage.url`` hidden, in place; returns it."""
    storage = data.get("storage")
    if isinstance(storage, dict) and storage.get("url"):
        storage["url"] = redact_url(storage["url"])
    return data


def is_postgres(url: str) -> bool:
    """Whether a storage URL names a PostgreSQL database."""
    return str(url).startswith(("postgresql:", "postgresql+", "postgres:"))


def worker_id() -> str:
    """``host:pid`` of this process."""
    return f"{socket.gethostname()}:{os.getpid()}"


def lock_key(study_name: str) -> int:
    """The 64-bit advisory-lock key of a study."""
    return int.from_bytes(hashlib.sha256(f"flipflow-opt:{study_name}".encode()).digest()[:8], "big", signed=True)


class AdvisoryLock:
    """A PostgreSQL session advisory lock (context manager, reusable). Each acquisition opens its own
    connection and closing it releases the lock, so a dropped connection between trials costs nothing and a
    killed holder's lock is released by the server with its session."""

    def __init__(self, url: str, study_name: str):
        import sqlalchemy

        self._engine = sqlalchemy.create_engine(url, poolclass=sqlalchemy.pool.NullPool,
                                                connect_args={"connect_timeout": 10})
        self._key = lock_key(study_name)
        self._text = sqlalchemy.text
        self._db_error = sqlalchemy.exc.SQLAlchemyError
        self._conn = None

    def __enter__(self):
        self._conn = self._engine.connect()
        self._conn.execute(self._text("SELECT pg_advisory_lock(:k)"), {"k": self._key})
        self._conn.commit()
        return self

    def __exit__(self, *exc):
        conn, self._conn = self._conn, None
        try:
            conn.execute(self._text("SELECT pg_advisory_unlock(:k)"), {"k": self._key})
            conn.commit()
        except self._db_error:  # a lost connection has released the lock already
            pass
        finally:
            conn.close()
        return False

    def close(self) -> None:
        """Dispose of the engine."""
        self._engine.dispose()


__all__ = ["AdvisoryLock", "is_postgres", "lock_key",
           "redact_config", "redact_url", "worker_id"]
