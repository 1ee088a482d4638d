"""Robustness to rubber ageing and temperature: how much the panel acceleration may fall, or the panel
stress rise, when the shear-spring damping drifts.

The drift scales the damping ratio ``xi_x`` and the damping ratio between the spring sets ``z_x`` by
``(1 ± drift)`` independently (default ±20 %); the y values ``xi_y``, ``z_y`` are scaled alike where the
problem ties them to x (a tie to an x variable, or equal values in the base machine, as in the paper's),
since one rubber compound ages as a whole (:meth:`Problem.drift_followers
<flipflow_opt.optimise.problem.Problem.drift_followers>`). The response is evaluated with the full model at
the four corners of that box: the acceleration falls monotonically with ξ and z in the paper's regressions
(eqs 30–31), so the worst case of a monotone response over the box lies on a corner.

Metrics added to the record (usable as constraints by name):

* ``robust_acceleration_drop`` [-]: ``(a0 − min a_corner)/a0`` (negative if every corner is higher);
* ``robust_stress_rise`` [-]: ``(max σ_corner − σ0)/σ0``;
* ``robust_min_acceleration_g`` [g], ``robust_max_stress_pa`` [Pa]: the worst corner values.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from flipflow_opt._validation import ParameterError, check_positive
from flipflow_opt.pipeline.design import Design

ROBUST_METRICS = ("robust_acceleration_drop", "robust_stress_rise", "robust_min_acceleration_g",
                  "robust_max_stress_pa")


@dataclass(frozen=True)
class Robustness:
    """Damping drift of the robustness constraint.

    Parameters
    ----------
    drift : float
        Fractional drift of ``xi_x`` and ``z_x`` [-], ``0 < drift < 1`` (default 0.2: ±20 %).
    max_acceleration_drop : float or None
        Largest allowed fall of ``panel_max_acceleration_g`` over the drift box, as a fraction of the
        nominal value [-] (None: not constrained, only reported).
    max_stress_rise : float or None
        Largest allowed rise of ``panel_max_stress_pa`` over the drift box, as a fraction [-].
    frequency_hz : float or None
        Opt-in: every damping corner is also evaluated at the operating frequency ± this [Hz] (a frequency
        converter setting, motor slip) — three times the corner evaluations (12 a trial).
    """

    drift: float = 0.2
    max_acceleration_drop: float | None = None
    max_stress_rise: float | None = None
    frequency_hz: float | None = None

    def __post_init__(self):
        check_positive("drift", self.drift)
        if self.drift >= 1.0:
            raise ParameterError("drift", self.drift, "a fraction < 1")
        f = self.frequency_hz
        if f is not None and not (isinstance(f, (int, float)) and not isinstance(f, bool) and 0.0 < f < 5.0):
            raise ParameterError("frequency_hz", f, "None or a frequency offset in (0, 5) Hz")
        for name in ("max_acceleration_drop", "max_stress_rise"):
            v = getattr(self, name)
            if v is not None and not (isinstance(v, (int, float)) and not isinstance(v, bool) and -1.0 < v < 10.0):
                raise ParameterError(name, v, "None or a fraction in (-1, 10)")

    @property
    def factors(self) -> list[tuple[float, float]]:
        """The corners ``(xi factor, z factor)`` of the drift box."""
        lo, hi = 1.0 - self.drift, 1.0 + self.drift
        return [(lo, lo), (lo, hi), (hi, lo), (hi, hi)]


_Y_PARTNER = {"xi_x": "xi_y", "z_x": "z_y"}


def _follows(b, name: str, follow) -> bool:
    y = _Y_PARTNER[name]
    if getattr(b, y) is None:  # a fractional y spring has no xi_y
        return False
    if follow is None:  # the machine's own tie: equal values
        return getattr(b, y) == getattr(b, name)
    return y in follow


def drifted_parameter(design: Design, name: str, factor: float, follow=None) -> Design:
    """``design`` with ``body.<name>`` (``xi_x`` or ``z_x``) scaled by ``factor``, and its y partner
    (``xi_y``, ``z_y``) scaled alike when it follows x.

    ``follow`` is the set of y fields that drift with their x value (:meth:`Problem.drift_followers
    <flipflow_opt.optimise.problem.Problem.drift_followers>` gives it from the problem's ties); None
    takes the machine's own tie, ``y == x`` (the paper's body has ``xi_y = xi_x``, ``z_y = z_x``).

    Raises ParameterError for ``xi_x`` of a fractional x shear spring (its damping is ``shear_x.C``)."""
    if name not in _Y_PARTNER:
        raise ParameterError("name", name, f"one of {tuple(_Y_PARTNER)}")
    b = design.body
    x = getattr(b, name)
    if x is None:
        raise ParameterError(f"body.{name}", None, "a Kelvin–Voigt x shear spring for the damping-drift robustness "
                             "check (a fractional spring's damping is set by shear_x.C)")
    kw = {name: x * factor}
    if _follows(b, name, follow):
        y = _Y_PARTNER[name]
        kw[y] = getattr(b, y) * factor
    return dataclasses.replace(design, body=dataclasses.replace(b, **kw))


def drifted_design(design: Design, xi_factor: float, z_factor: float, follow=None) -> Design:
    """``design`` with ``xi_x`` and ``z_x`` scaled (and ``xi_y``, ``z_y`` where they follow, see
    :func:`drifted_parameter`).

    Raises ParameterError for a fractional x shear spring (its damping is ``shear_x.C``, not ``xi_x``)."""
    return drifted_parameter(drifted_parameter(design, "xi_x", xi_factor, follow), "z_x", z_factor, follow)


def single_drift_designs(design: Design, drift: float = 0.2, follow=None) -> list[tuple[str, Design]]:
    """The one-at-a-time drift cases of a design review: ``xi_x`` and ``z_x`` each × (1 ∓ drift) with the
    other at its value (y values follow as in :func:`drifted_parameter`). A fractional x spring has no
    ``xi_x``, so only ``z_x`` drifts. Returns ``[(label, design)]``."""
    names = ("xi_x", "z_x") if design.body.xi_x is not None else ("z_x",)
    return [(f"{name} × {f:g}", drifted_parameter(design, name, f, follow))
            for name in names for f in (1.0 - drift, 1.0 + drift)]


def robustness_metrics(design: Design, record: dict, spec: Robustness, evaluate=None, follow=None) -> dict:
    """The robustness metrics of a design whose nominal ``record`` is known, from full-model evaluations at
    the corners of the drift box (``evaluate(design) -> record``, default the pipeline's; ``follow`` as in
    :func:`drifted_parameter`). A failed corner evaluation makes the result
    ``{"status": "failed: robustness corner …"}``."""
    if evaluate is None:
        from flipflow_opt.pipeline.evaluation import evaluate
    a0, s0 = float(record["panel_max_acceleration_g"]), float(record["panel_max_stress_pa"])
    if not (a0 > 0.0 and s0 > 0.0):
        return {"status": "failed: robustness needs a positive nominal acceleration and stress "
                          f"(got {a0:g} g, {s0:g} Pa)"}
    accs, stresses, corners = [], [], []
    # with a frequency offset every corner is also evaluated at f ± Δ, beside f itself: the response is not
    # monotonic in f (a resonance and an anti-resonance are near), so the box's f-corners alone can miss the
    # worst case at the nominal frequency
    offsets = (0.0,) if spec.frequency_hz is None else (-spec.frequency_hz, 0.0, spec.frequency_hz)
    for fx, fz in spec.factors:
        for df in offsets:
            d = drifted_design(design, fx, fz, follow)
            if df:
                d = d.replace_path("operating_hz", design.operating_hz + df)
            rec = evaluate(d)
            where = f"xi x{fx:g}, z x{fz:g}" + (f", f {df:+g} Hz" if df else "")
            if rec["status"] != "ok":
                return {"status": f"failed: robustness corner {where}: {rec['status']}"}
            accs.append(float(rec["panel_max_acceleration_g"]))
            stresses.append(float(rec["panel_max_stress_pa"]))
            corners.append({"xi_factor": fx, "z_factor": fz, "operating_hz": d.operating_hz,
                            "panel_max_acceleration_g": accs[-1], "panel_max_stress_pa": stresses[-1]})
    return {
        "robust_acceleration_drop": (a0 - min(accs)) / a0,
        "robust_stress_rise": (max(stresses) - s0) / s0,
        "robust_min_acceleration_g": min(accs),
        "robust_max_stress_pa": max(stresses),
        "robust_corners": corners,
    }


def regression_sweep_designs(design: Design, drift: float = 0.2, n_points: int = 7, follow=None) -> dict[str, list]:
    """One-variable sweeps through ``design`` for the paper's damping regressions (eqs 30–31): ``xi_x`` (with
    ``z_x`` fixed) and ``z_x`` (with ``xi_x`` fixed) over ``value·[1 − drift, 1 + drift]``, every other
    field at its value in ``design`` — the regressions' validity domain (y values follow as in
    :func:`drifted_parameter`). Returns ``{name: [(x, design)]}``."""
    out = {}
    for name, (fx, fz) in (("xi_x", (1.0, 0.0)), ("z_x", (0.0, 1.0))):
        factors = [1.0 - drift + 2.0 * drift * i / (n_points - 1) for i in range(n_points)]
        pts = []
        for f in factors:
            d = drifted_design(design, f if fx else 1.0, f if fz else 1.0, follow)
            pts.append((getattr(d.body, name), d))
        out[name] = pts
    return out


def drift_regressions(design: Design, sweeps: dict[str, list], records: dict[str, list], drift: float,
                      metric: str = "panel_max_acceleration_g") -> dict:
    """Fit the paper's regression forms (AICc choice among eq 30, eq 31 and linear) to the sweeps of
    :func:`regression_sweep_designs` and return, per variable, the chosen form, R², RSS, MSR and the
    elasticity ``d ln y/d ln x`` at the design, plus the drop over the drift corners that the two fits
    predict together (a separable estimate: ``y(s·ξ, t·z)/y0 ≈ f_ξ(s·ξ)/f_ξ(ξ) · f_z(t·z)/f_z(z)``)."""
    from surrogates.regression import select_model

    fits, ratio = {}, {}
    for name, pts in sweeps.items():
        ok = [(x, r[metric]) for (x, _), r in zip(pts, records[name]) if r.get("status") == "ok"]
        if len(ok) < 6:
            return {"error": f"{name} sweep: only {len(ok)} of {len(pts)} evaluations succeeded"}
        xs, ys = zip(*ok)
        sel = select_model(xs, ys, cv=False)
        m = sel.winner
        x0 = float(getattr(design.body, name))
        fits[name] = {"model": m.name, "r2": m.r2, "rss": m.rss, "msr": m.msr, "identifiable": m.identifiable,
                      "elasticity": float(m.elasticity(x0)), "domain": list(m.domain)}
        ratio[name] = {f: float(m.predict(x0 * f) / m.predict(x0)) for f in (1.0 - drift, 1.0 + drift)}
    corners = [ratio["xi_x"][fx] * ratio["z_x"][fz] for fx, fz in Robustness(drift).factors]
    return {"metric": metric, "fits": fits, "predicted_drop": 1.0 - min(corners)}


__all__ = ["ROBUST_METRICS", "Robustness", "drift_regressions", "drifted_design", "drifted_parameter",
           "regression_sweep_designs", "robustness_metrics", "single_drift_designs"]
