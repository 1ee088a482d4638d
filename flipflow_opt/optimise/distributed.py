"""Many processes on many machines on one study: an RDB storage (PostgreSQL) with heartbeats.

* **Exact budget.** Each worker takes a PostgreSQL advisory lock (one per study name) around "fail the
  stale trials, count, ask": no two workers can both see room for the last trial, so the finished trials
  never exceed the budget (Optuna's ``MaxTrialsCallback`` counts without a lock and can overshoot). The
  lock belongs to the worker's database session, so a killed worker releases it with its connection.
* **Killed workers.** A running trial records a heartbeat every ``heartbeat_s`` seconds from a thread;
  a trial whose heartbeat is older than the grace period (3 × the interval) is failed as stale (user
  attribute ``stale = True``) by the next worker that takes the lock, and does not count. While the
  budget is taken by running trials a worker waits rather than leaves, so a stale trial's slot is
  refilled.
* **Provenance.** Every trial records the worker (``host:pid``) that ran it.

Other RDB back ends (SQLite) use the same heartbeat rules with the local file lock instead.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import re
import socket
import threading

from optuna.trial import TrialState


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
        except Exception:  # noqa: BLE001 - a lost connection has released the lock already
            pass
        finally:
            conn.close()
        return False

    def close(self) -> None:
        """Dispose of the engine."""
        self._engine.dispose()


@contextlib.contextmanager
def heartbeat(storage, trial_id: int, interval_s: float):
    """Record the trial's heartbeat now and every ``interval_s`` seconds until the block ends."""
    storage.record_heartbeat(trial_id)
    stop = threading.Event()

    def beat():
        while not stop.wait(interval_s):
            try:
                storage.record_heartbeat(trial_id)
            except Exception:  # noqa: BLE001 - a lost beat is tolerated; the grace period covers it
                pass

    th = threading.Thread(target=beat, name=f"heartbeat-{trial_id}", daemon=True)
    th.start()
    try:
        yield
    finally:
        stop.set()
        th.join()


def fail_as_stale(storage, trial_id: int) -> bool:
    """Fail a running trial as stale: user attribute ``stale = True`` (so it is not counted towards the budget)
    and state FAIL. Returns whether this call changed its state."""
    storage.set_trial_user_attr(trial_id, "stale", True)
    return bool(storage.set_trial_state_values(trial_id, state=TrialState.FAIL))


def fail_stale_by_heartbeat(study) -> int:
    """Fail (as stale) the running trials whose heartbeat is older than the storage's grace period, and the
    running trials that carry no ``worker`` attribute: a worker asks, records the first heartbeat and sets
    that attribute inside the ask lock, so a caller holding the lock that sees such a trial knows its worker
    died in between. Returns how many were failed. Call with the ask lock held."""
    storage = study._storage
    stale = set(storage._get_stale_trial_ids(study._study_id))  # the database's clock, not this machine's
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        if "worker" not in t.user_attrs:
            stale.add(t._trial_id)
    n = 0
    for tid in sorted(stale):
        try:
            n += fail_as_stale(storage, tid)
        except Exception:  # noqa: BLE001 - another worker finished or failed it first
            pass
    return n


__all__ = ["AdvisoryLock", "fail_as_stale", "fail_stale_by_heartbeat", "heartbeat", "is_postgres", "lock_key",
           "redact_config", "redact_url", "worker_id"]
