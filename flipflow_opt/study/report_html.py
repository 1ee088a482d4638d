"""A self-contained ``report.html`` beside a study's ``report.md``: the same text and tables (markdown-it),
every figure of the output directory embedded as a PNG data URI, a small inline stylesheet — no external
resources, so a reviewer can open it from an e-mail attachment."""

from __future__ import annotations

import base64
import html
from pathlib import Path

from markdown_it import MarkdownIt

_STYLE = """body{font-family:system-ui,sans-serif;max-width:60rem;margin:2rem auto;padding:0 1rem;line-height:1.45}
table{border-collapse:collapse;margin:1rem 0;font-size:.9rem}th,td{border:1px solid #bbb;padding:.25rem .5rem}
th{background:#eee}code,pre{background:#f5f5f5}pre{padding:.5rem;overflow:auto}
figure{margin:1.5rem 0}img{max-width:100%}figcaption{font-size:.85rem;color:#555}"""


def report_html(markdown_text: str, figures: list[Path], title: str) -> str:
    """The HTML page of ``markdown_text`` with ``figures`` (PNG files) embedded at the end."""
    body = MarkdownIt("commonmark").enable("table").render(markdown_text)
    figs = []
    for p in figures:
        data = base64.b64encode(Path(p).read_bytes()).decode("ascii")
        figs.append(f'<figure><img alt="{html.escape(p.stem)}" src="data:image/png;base64,{data}">'
                    f"<figcaption>{html.escape(p.name)}</figcaption></figure>")
    section = "<h2>Figures (embedded)</h2>\n" + "\n".join(figs) if figs else ""
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
            f"<style>{_STYLE}</style></head><body>\n{body}\n{section}\n</body></html>\n")


def write_report_html(out_dir: Path, title: str) -> Path:
    """Write ``out_dir/report.html`` from ``out_dir/report.md`` and every ``*.png`` there (sorted)."""
    out_dir = Path(out_dir)
    text = (out_dir / "report.md").read_text(encoding="utf-8")
    page = report_html(text, sorted(out_dir.glob("*.png")), title)
    path = out_dir / "report.html"
    path.write_text(page, encoding="utf-8")
    return path
