"""Which running trials are alive: the owner process of each trial and a heartbeat for every storage.

A trial that a process asks for carries, from inside the ask lock, its owner: host name, pid, the
process's start time and the machine's boot id (and PID namespace) — ``owner`` in the trial's user
attributes. A running trial is **stale** (failed, not counted, its slot refilled) only when

* its owner runs on this machine (same host, boot and PID namespace) and that process is provably gone:
  no process with the pid, or one with another start time (the pid was reused); or
* its heartbeat is older than the grace period (3 heartbeats): the RDB heartbeat table on SQLite and
  PostgreSQL (the database's clock), the ``heartbeat_unix`` user attribute on a journal file (the wall
  clock of the machines sharing it); or
* it has no owner: a process asks, then records the owner inside the same lock, so a lock holder that
  sees a running trial without one knows its process died in between.

A live process on this machine whose trial is evaluating is never failed, whatever another run of the
same study does. Where ``/proc`` is missing (not Linux) the owner cannot be checked and only the
heartbeat decides.
"""

from __future__ import annotations

import contextlib
import logging
import os
import socket
import threading
import time
from pathlib import Path

from optuna.exceptions import UpdateFinishedTrialError
from optuna.trial import TrialState
from sqlalchemy.exc import SQLAlchemyError

from flipflow_opt.optimise.optuna_adapter import stale_trial_ids, storage_of, study_id, trial_id

log = logging.getLogger(__name__)

OWNER_ATTR = "owner"
HEARTBEAT_ATTR = "heartbeat_unix"
GRACE_BEATS = 3  # a trial silent for this many heartbeats is stale


def _read(path: str) -> str | None:
    try:
        return Path(path).read_text().strip()
    except OSError:
        return None


def _start_ticks(pid: int) -> int | None:
    """Start time of process ``pid`` in clock ticks after boot (``/proc/PID/stat`` field 22), None if absent."""
    text = _read(f"/proc/{int(pid)}/stat")
    if not text:
        return None
    try:  # the command name (field 2) may hold spaces and parentheses: split after its closing one
        return int(text.rsplit(")", 1)[1].split()[19])
    except (IndexError, ValueError):
        return None


def _pid_namespace() -> str | None:
    try:
        return os.readlink("/proc/self/ns/pid")
    except OSError:
        return None


def process_identity(pid: int | None = None) -> dict:
    """This process's identity as recorded in a trial's ``owner``: ``host``, ``pid``, ``start_ticks``,
    ``boot_id``, ``pid_ns`` (the last three None where ``/proc`` is missing) and ``since_unix``."""
    pid = os.getpid() if pid is None else int(pid)
    return {"host": socket.gethostname(), "pid": pid, "start_ticks": _start_ticks(pid),
            "boot_id": _read("/proc/sys/kernel/random/boot_id"), "pid_ns": _pid_namespace(),
            "since_unix": time.time()}


def owner_alive(owner: dict) -> bool | None:
    """Whether the owner process of a trial is alive: True or False when it runs on this machine (same host,
    boot and PID namespace), None when that cannot be told (another machine, or no ``/proc``)."""
    me = process_identity()
    if (owner.get("start_ticks") is None or me["boot_id"] is None or owner.get("host") != me["host"]
            or owner.get("boot_id") != me["boot_id"] or owner.get("pid_ns") != me["pid_ns"]):
        return None
    return _start_ticks(int(owner["pid"])) == int(owner["start_ticks"])


def claim(storage, trial_id: int, worker: str, seed: int | None) -> None:
    """Record the owner of a trial just asked (call inside the ask lock): ``owner``, ``worker`` (host:pid)
    and the sampler seed of the asking process."""
    storage.set_trial_user_attr(trial_id, OWNER_ATTR, process_identity())
    storage.set_trial_user_attr(trial_id, "worker", worker)
    if seed is not None:
        storage.set_trial_user_attr(trial_id, "seed", int(seed))


def stale_reason(trial, *, grace_s: float, rdb_stale: set[int] | None, now: float | None = None) -> str | None:
    """Why a RUNNING trial is stale, or None if it may be alive (the rules of this module's docstring).
    ``rdb_stale`` holds the trial ids an RDB's heartbeat table calls stale (None on a journal file)."""
    owner = trial.user_attrs.get(OWNER_ATTR)
    if owner is None:
        if "worker" in trial.user_attrs and rdb_stale is not None:  # asked by an earlier version on an RDB
            return "no heartbeat for 3 beats" if trial_id(trial) in rdb_stale else None
        return "no owner recorded: its process died between ask and start"
    alive = owner_alive(owner)
    who = f"{owner.get('host')}:{owner.get('pid')}"
    if alive is False:
        return f"its process {who} has exited"
    if rdb_stale is not None:
        if trial_id(trial) in rdb_stale:
            return f"no heartbeat from {who} for {GRACE_BEATS} beats"
        return None
    now = time.time() if now is None else now
    last = max(float(owner.get("since_unix") or 0.0), float(trial.user_attrs.get(HEARTBEAT_ATTR) or 0.0))
    if now - last > grace_s:
        return f"no heartbeat from {who} for {now - last:.0f} s (grace {grace_s:g} s)"
    return None


def fail_as_stale(storage, trial_id: int, reason: str = "stale") -> bool:
    """Fail a running trial as stale: user attributes ``stale = True`` and ``stale_reason`` (so it is not
    counted towards the budget) and state FAIL. Returns whether this call changed its state."""
    storage.set_trial_user_attr(trial_id, "stale", True)
    storage.set_trial_user_attr(trial_id, "stale_reason", reason)
    return bool(storage.set_trial_state_values(trial_id, state=TrialState.FAIL))


def fail_stale_trials(study, *, heartbeat_s: float, rdb: bool) -> list[tuple[int, str]]:
    """Fail every stale running trial of ``study`` (call with the ask lock held); returns ``(number, reason)``
    of each one failed. ``rdb``: the storage has Optuna's heartbeat table (SQLite, PostgreSQL)."""
    storage = storage_of(study)
    running = study.get_trials(deepcopy=False, states=(TrialState.RUNNING,))
    if not running:
        return []
    rdb_stale = set(stale_trial_ids(storage, study_id(study))) if rdb else None
    out = []
    for t in running:
        reason = stale_reason(t, grace_s=GRACE_BEATS * heartbeat_s, rdb_stale=rdb_stale)
        if reason is None:
            continue
        try:
            if fail_as_stale(storage, trial_id(t), reason):
                out.append((t.number, reason))
        except UpdateFinishedTrialError:  # its process finished it meanwhile
            continue
    return out


@contextlib.contextmanager
def heartbeat(storage, trial_id: int, interval_s: float, *, rdb: bool):
    """Beat for a running trial every ``interval_s`` seconds until the block ends: Optuna's RDB heartbeat, or
    the ``heartbeat_unix`` user attribute on a journal file. The first beat is the asker's, inside the ask
    lock (the RDB's first heartbeat, the owner's ``since_unix``), so a short trial writes no further beat."""
    def beat():
        if rdb:
            storage.record_heartbeat(trial_id)
        else:
            storage.set_trial_user_attr(trial_id, HEARTBEAT_ATTR, time.time())

    stop = threading.Event()

    def loop():
        while not stop.wait(interval_s):
            try:
                beat()
            except (SQLAlchemyError, OSError, UpdateFinishedTrialError) as err:  # the grace period covers a lost beat
                log.debug("heartbeat of trial %s failed: %s", trial_id, err)

    th = threading.Thread(target=loop, name=f"heartbeat-{trial_id}", daemon=True)
    th.start()
    try:
        yield
    finally:
        stop.set()
        th.join()


__all__ = ["GRACE_BEATS", "HEARTBEAT_ATTR", "OWNER_ATTR", "claim", "fail_as_stale", "fail_stale_trials",
           "heartbeat", "owner_alive", "process_identity", "stale_reason"]
