"""Cache of metrics records keyed by a design's content, the code version and the solver settings."""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

import flipflow_opt


def canonical(obj):
    """A JSON-able canonical form of nested frozen dataclasses (type names and init fields)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {"__type__": type(obj).__name__,
                **{f.name: canonical(getattr(obj, f.name)) for f in dataclasses.fields(obj) if f.init}}
    if isinstance(obj, (list, tuple)):
        return [canonical(v) for v in obj]
    if isinstance(obj, complex):
        return {"re": obj.real, "im": obj.imag}
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, (bool, int, float, str)) or obj is None:
        return obj
    raise TypeError(f"cannot key a {type(obj).__name__}")


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """Package version plus a hash of the package's source files (changes with any code change)."""
    root = Path(flipflow_opt.__file__).resolve().parent
    h = hashlib.sha256(flipflow_opt.__version__.encode())
    for p in sorted(root.rglob("*.py")):
        h.update(str(p.relative_to(root)).encode())
        h.update(p.read_bytes())
    return f"{flipflow_opt.__version__}+{h.hexdigest()[:16]}"


def design_key(design) -> str:
    """SHA-256 of the design's canonical content (solver settings included) and the code version."""
    text = json.dumps({"design": canonical(design), "code": code_version()}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


class EvaluationCache:
    """Records by :func:`design_key`, in memory and optionally in a directory (one JSON file per key,
    written atomically, so several processes may share it)."""

    def __init__(self, directory: str | Path | None = None):
        self.directory = Path(directory) if directory is not None else None
        if self.directory is not None:
            self.directory.mkdir(parents=True, exist_ok=True)
        self._mem: dict[str, dict] = {}
        self.hits = 0
        self.misses = 0

    def get(self, key: str) -> dict | None:
        """The cached record, or None."""
        rec = self._mem.get(key)
        if rec is None and self.directory is not None:
            path = self.directory / f"{key}.json"
            if path.is_file():
                try:
                    rec = json.loads(path.read_text())
                except (OSError, json.JSONDecodeError):
                    rec = None
                if rec is not None:
                    self._mem[key] = rec
        if rec is None:
            self.misses += 1
            return None
        self.hits += 1
        return dict(rec)

    def put(self, key: str, record: dict) -> None:
        """Store a record."""
        self._mem[key] = dict(record)
        if self.directory is not None:
            fd, tmp = tempfile.mkstemp(dir=self.directory, prefix=".tmp-", suffix=".json")
            with os.fdopen(fd, "w") as fh:
                json.dump(record, fh)
            os.replace(tmp, self.directory / f"{key}.json")

    def __len__(self) -> int:
        return len(self._mem)


#: The process-wide default cache of :func:`evaluate_many`.
DEFAULT_CACHE = EvaluationCache()
