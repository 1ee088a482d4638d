"""Provenance of a study run: config hash, package versions, git revision, seeds, machine."""

from __future__ import annotations

import datetime as _dt
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path

from flipflow_opt.optimise.distributed import redact_config, redact_url

PACKAGES = ("flipflow-opt", "casadi", "numpy", "scipy", "optuna", "pandas", "matplotlib", "pydantic")


def package_versions(packages=PACKAGES) -> dict:
    """Installed versions of the packages a result depends on (``None`` if not installed)."""
    out = {}
    for name in packages:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def git_revision(path: Path | None = None) -> dict:
    """Git commit and dirty flag of the source tree holding ``path`` (this package by default)."""
    where = Path(path) if path is not None else Path(__file__).resolve().parent
    try:
        rev = subprocess.run(["git", "-C", str(where), "rev-parse", "HEAD"], capture_output=True, text=True,
                             timeout=10)
        if rev.returncode != 0:
            return {"commit": None, "dirty": None, "note": "not a git checkout (installed package)"}
        dirty = subprocess.run(["git", "-C", str(where), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10)
        return {"commit": rev.stdout.strip(), "dirty": bool(dirty.stdout.strip())}
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None, "note": "git not available"}


def provenance(config, config_path: str | None, seeds: dict | None = None, extra: dict | None = None) -> dict:
    """Provenance record of one study run (written as ``provenance.json``)."""
    rec = {
        "config_path": config_path,
        "config_hash": config.config_hash(),
        "config": redact_config(config.model_dump(mode="json")),
        "seeds": seeds or {"study": config.study.seed},
        "versions": package_versions(),
        "git": git_revision(),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "created_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "command": [redact_url(a) for a in sys.argv],  # a storage URL's password is never written
    }
    if extra:
        rec.update(extra)
    return rec
