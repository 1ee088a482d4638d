"""A strip's bed figures over a record, from the kernel's accumulators (:data:`flipflow_opt.panel.kernel.BED_ACC_SIZE`).

- ``bed_airborne_fraction``: the share of the bed's mass-time in flight (every interior node's bed, weighted by
  its mass and the time it flies) [-].
- ``bed_throw_height_m``: the largest height of a flying bed above its node, along the deck's normal [m].
- ``bed_ejection_speed_m_s``: the largest normal speed of a bed at take-off [m/s].
- ``bed_landing_speed_m_s``: the largest normal speed of a bed relative to its node at landing [m/s].
- ``bed_impact_power_w_m2``: the mean power lost in landings per m² of panel [W/m²].

An orbit's figures are over its recorded periods; a window's are statistics of these per period.
"""

from __future__ import annotations

from flipflow_opt.panel import kernel

BED_KEYS = ("bed_airborne_fraction", "bed_throw_height_m", "bed_ejection_speed_m_s", "bed_landing_speed_m_s",
            "bed_impact_power_w_m2")


def bed_figures(acc, bed_mass: float, n_elements: int, span_m: float) -> dict:
    """The figures of the module docstring from a record's accumulators ``acc``, with ``bed_mass`` the bed per
    interior node [kg per m of width], ``n_elements`` the strip's elements and ``span_m`` its span [m]."""
    duration = float(acc[kernel.BED_TIME])
    if duration <= 0.0:
        return dict.fromkeys(BED_KEYS, 0.0)
    return {"bed_airborne_fraction": float(acc[kernel.BED_AIRBORNE]) / (bed_mass * (n_elements - 1) * duration),
            "bed_throw_height_m": float(acc[kernel.BED_THROW]),
            "bed_ejection_speed_m_s": float(acc[kernel.BED_EJECT]),
            "bed_landing_speed_m_s": float(acc[kernel.BED_LAND]),
            "bed_impact_power_w_m2": float(acc[kernel.BED_LOSS]) / duration / span_m}


__all__ = ["BED_KEYS", "bed_figures"]
