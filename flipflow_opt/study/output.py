"""Writing a study's outputs without damaging earlier results, and progress messages."""

from __future__ import annotations

import json
import logging
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np

log = logging.getLogger("flipflow_opt.study")


class Progress:
    """Progress of a study's steps as log lines (INFO, logger ``flipflow_opt.study``; ``quiet`` silences
    them; the command line shows them on stderr)."""

    def __init__(self, total: int | None = None, quiet: bool = False):
        self.total = total
        self.quiet = quiet
        self.count = 0

    def step(self, message: str) -> None:
        """Report the start of the next step."""
        self.count += 1
        if not self.quiet:
            head = f"[{self.count}/{self.total}] " if self.total else ""
            log.info("%s%s", head, message)

    def note(self, message: str) -> None:
        """An informational line."""
        if not self.quiet:
            log.info("      %s", message)


def _json_default(o):
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def write_json(path: Path, data) -> None:
    """Write ``data`` as indented JSON (numpy scalars and arrays converted)."""
    Path(path).write_text(json.dumps(data, indent=2, default=_json_default) + "\n", encoding="utf-8")


@contextmanager
def staged_output_dir(final: Path):
    """Yield a fresh staging directory beside ``final``; on success (after writing ``report.html`` from a
    ``report.md`` there) it replaces ``final`` atomically (the old results are removed only after the new ones
    are in place), on error it is deleted and ``final`` is left untouched."""
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{final.name}.tmp-", dir=final.parent))
    try:
        yield stage
        if (stage / "report.md").is_file():  # every study's report also as one self-contained page
            from flipflow_opt.study.report_html import write_report_html

            write_report_html(stage, final.name)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    old = None
    if final.exists():
        old = final.parent / f".{final.name}.old-{stage.name.rsplit('-', 1)[-1]}"
        final.rename(old)
    stage.rename(final)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
