"""Figures of the studies (matplotlib's object API: nothing is drawn at import or on a screen)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure


def save_figure(fig: Figure, stem: Path) -> list[Path]:
    """Save ``fig`` as ``stem.png`` (150 dpi) and ``stem.svg`` (text kept as text, ``svg.fonttype = "none"``,
    so a reviewer can search and copy labels); return the paths."""
    import matplotlib

    stem = Path(stem)
    paths = [stem.with_suffix(".png"), stem.with_suffix(".svg")]
    fig.savefig(paths[0], dpi=150, bbox_inches="tight")
    with matplotlib.rc_context({"svg.fonttype": "none"}):
        fig.savefig(paths[1], bbox_inches="tight")
    return paths


#: metric-name suffix → (unit shown, factor from the stored SI value), longest suffix first
_UNITS = (("_n_s_m", "N·s/m", 1.0), ("_m_s", "m/s", 1.0), ("_pa", "kPa", 1e-3), ("_hz", "Hz", 1.0),
          ("_deg", "deg", 1.0), ("_g", "g", 1.0), ("_m", "mm", 1e3), ("_w", "W", 1.0), ("_n", "N", 1.0))


def metric_axis(name: str) -> tuple[str, float]:
    """Axis label with its unit and the factor to apply to stored values, e.g. ``panel_max_stress_pa`` →
    ``("panel max stress [kPa]", 1e-3)``; names without a unit suffix are returned as they are."""
    if name == "operating_hz":
        return "operating frequency [Hz]", 1.0
    for suffix, unit, factor in _UNITS:
        if name.endswith(suffix):
            return f"{name[: -len(suffix)].replace('_', ' ')} [{unit}]", factor
    return name.replace("_", " "), 1.0


def value_with_unit(name: str, value: float) -> str:
    """``700 kPa`` for ``panel_max_stress_pa`` = 7e5 (the unit of :func:`metric_axis`)."""
    label, factor = metric_axis(name)
    unit = label.rsplit("[", 1)[1].rstrip("]") if "[" in label else ""
    return f"{value * factor:g} {unit}".strip()


def curve_family(freq_hz, families: list[tuple[str, dict]], ylabel: str, marks: dict | None = None,
                 logy: bool = False) -> Figure:
    """Side-by-side panels, one per ``(title, {label: y})`` family, against frequency [Hz]."""
    fig = Figure(figsize=(5.0 * len(families), 3.8))
    axes = fig.subplots(1, len(families), squeeze=False)[0]
    for ax, (title, curves) in zip(axes, families):
        for label, y in curves.items():
            ax.plot(freq_hz, y, label=label, lw=1.2)
        styles = ("--", ":", "-.", (0, (5, 1)))
        for k, (label, value) in enumerate((marks or {}).items()):  # in the legend: close values never overlap
            ax.axhline(value, ls=styles[k % len(styles)], lw=1.0, color="k", alpha=0.7, label=f"{label} ({value:g})")
        if logy:
            ax.set_yscale("log")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("excitation frequency [Hz]")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def sweep_history(df, title: str) -> Figure:
    """Excitation frequency and the x accelerations of both frames against time."""
    fig = Figure(figsize=(8.0, 6.0))
    ax0, ax1, ax2 = fig.subplots(3, 1, sharex=True)
    ax0.plot(df["t_s"], df["freq_hz"], color="k", lw=1)
    ax0.set_ylabel("frequency [Hz]")
    ax1.plot(df["t_s"], df["ax1_g"], lw=0.5)
    ax1.set_ylabel("fixed frame a_x [g]")
    ax2.plot(df["t_s"], df["ax2_g"], lw=0.5, color="tab:red")
    ax2.set_ylabel("floating frame a_x [g]")
    ax2.set_xlabel("time [s]")
    for ax in (ax0, ax1, ax2):
        ax.grid(True, alpha=0.3)
    ax0.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def spectra(spectra_by_label: dict, title: str, f_max_hz: float = 30.0, marks_hz=()) -> Figure:
    """Amplitude spectra ``{label: Spectrum}`` up to ``f_max_hz``, with vertical marks."""
    fig = Figure(figsize=(7.0, 3.8))
    ax = fig.subplots()
    for label, s in spectra_by_label.items():
        sel = s.freq_hz <= f_max_hz
        ax.plot(s.freq_hz[sel], s.amplitude[sel], label=label, lw=1)
    for f in marks_hz:
        ax.axvline(f, ls=":", color="k", lw=0.8)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("amplitude [g] (Blackman, coherent gain corrected)")
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def orbit_of(row) -> str:
    """The panel orbit of a record or table row (``panel_orbit``; from ``panel_converged`` and
    ``panel_period_multiple`` for tables written before that column existed; ``failed`` for a failed run)."""
    if str(row.get("status", "ok")) != "ok":
        return "failed"
    orbit = row.get("panel_orbit")
    if isinstance(orbit, str) and orbit:
        return orbit
    if str(row.get("panel_converged")) == "True":
        m = row.get("panel_period_multiple")
        return f"period-{int(float(m))}" if m is not None and str(m) != "nan" else "settled"
    return "unsettled"


def orbit_table(df, col: str) -> str:
    """Markdown table of each sweep point's orbit: the swept value, the orbit, acceleration and stress."""
    rows = [{col: r[col], "orbit": orbit_of(r),
             "panel acc. [g]": (f"{float(r['panel_max_acceleration_g']):.4g}"
                                if str(r.get("status")) == "ok" else "—"),
             "panel max stress [kPa]": (f"{float(r['panel_max_stress_pa']) / 1e3:.4g}"
                                        if str(r.get("status")) == "ok" else "—")}
            for r in df.sort_values(col).to_dict("records")]
    return markdown_table(rows)


def markdown_table(rows: list[dict], columns: list[str] | None = None, fmt: str = "{:.4g}") -> str:
    """A GitHub-markdown table of ``rows`` (numbers formatted with ``fmt``)."""
    if not rows:
        return ""
    cols = columns or list(rows[0])

    def cell(v):
        if isinstance(v, (float, np.floating)):
            return "" if np.isnan(v) else fmt.format(v)
        return str(v)

    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(cell(r.get(c, "")) for c in cols) + " |" for r in rows]
    return "\n".join(lines)
