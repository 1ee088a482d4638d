"""The problem hash that keys a stored optimisation study, by version.

A study stores its hash and the hash version (``problem_hash_version``; absent: version 1, the studies
stored before versions existed; read by :func:`flipflow_opt.optimise.lifecycle.stored_hash_version`).
Opening a study recomputes the hash of the config *by the stored study's version*, so a new version never
orphans stored studies; new studies take :data:`PROBLEM_HASH_VERSION`.
Add a version (and leave the earlier functions alone) whenever a new config option would change the hash
of an unchanged problem.

* **1** — the problem part of the config (machine incl. solver settings, design, objectives, constraints,
  method without its budget, seed; robustness when set). Its special cases are frozen as they were, so that
  it reproduces the hashes of the studies stored before versions existed exactly: the surrogate method's
  options only for that method, ``prescreen`` only for pre-screened NSGA-II (as its value in force), every
  other ``[method]`` option whatever the method.
* **2** — the same problem part with ``[method]`` reduced to the method's name and the options that method
  reads (:data:`flipflow_opt.optimise.samplers.METHOD_OPTIONS`, values in force), ``robustness`` always
  present (``null`` without the table), the version itself, and every unset (``None``) key of the other
  parts left out — so a new optional config key never changes the hash of a problem that does not set it.

* **3** — version 2 on the config as it is dumped (the deck's keys in ``[machine.deck]``), with
  ``hash_version = 3``.

Every version sees ``[machine.load] pressure_pa`` as the ``machine.panel.pressure_pa`` it was before the load
table existed, and the load's other keys only while set (:func:`_before_the_load`).

Version 1 also leaves out the keys added after it while they are unset (:data:`AFTER_V1`). Versions 1 and 2
see the config as it was dumped before ``[machine.deck]`` took over ``machine.lump_panel_mass`` and
``machine.panel.width_m`` (:func:`_before_the_deck`).
"""

from __future__ import annotations

import hashlib
import json

from flipflow_opt.optimise.samplers import METHOD_OPTIONS

PROBLEM_HASH_VERSION = 3
PROBLEM_PARTS = ("machine", "design", "objectives", "constraints")
#: config keys added after hash version 1, left out of its hash while unset (so that it stays frozen)
AFTER_V1 = (("machine", "panel", "left_clamp"), ("machine", "panel", "right_clamp"), ("machine", "panel", "fatigue"),
            ("machine", "panel", "accelerometer_hz"), ("machine", "panel", "gross_motion_hz"),
            *(("machine", "solver", k) for k in ("max_period", "window_periods", "window_percentile",
                                                 "twin_periods", "twin_perturbation_m", "twin_growth",
                                                 "formulation", "imex_lag_tol", "start_perturbation_m",
                                                 "ci_half_width", "unsettled_half_width", "ci_figures",
                                                 "bootstrap_seed")),
            ("robustness", "frequency_hz"), ("machine", "coupling"), ("machine", "startup"), ("machine", "load"))


def _before_the_deck(d: dict) -> dict:
    """The dumped config as it was before ``[machine.deck]`` existed (versions 1 and 2 are frozen): the deck's
    ``lump_mass`` as ``machine.lump_panel_mass`` (default False), its ``width_m`` as ``machine.panel.width_m``
    (unset: None), and its other keys only while set — so an unchanged problem keeps its hash."""
    m = d["machine"]
    deck = dict(m.pop("deck", None) or {})
    m["lump_panel_mass"] = bool(deck.pop("lump_mass", None) or False)
    m["panel"]["width_m"] = deck.pop("width_m", None)
    rest = {k: v for k, v in deck.items() if v is not None}
    if rest:
        m["deck"] = rest
    return d


def _before_the_load(d: dict) -> dict:
    """The dumped config as it was before ``[machine.load]`` took over ``machine.panel.pressure_pa`` (every version
    sees it so, and an unchanged problem keeps its hash): the load's ``pressure_pa`` as the panel's (unset: None),
    ``model = "none"`` as a pressure of 0 and ``"pressure"`` as nothing (the old panel's load), its other keys
    only while set."""
    m = d["machine"]
    load = dict(m.pop("load", None) or {})
    m["panel"]["pressure_pa"] = load.pop("pressure_pa", None)
    model = load.pop("model", None)
    if model == "none":  # the panel without material: the old pressure of 0
        m["panel"]["pressure_pa"] = 0.0
    elif model not in (None, "pressure"):  # "pressure" is the old panel's load
        load["model"] = model
    rest = {k: v for k, v in load.items() if v is not None}
    if rest:
        m["load"] = rest
    return d


def _drop_unset(d: dict, paths) -> dict:
    for path in paths:
        node = d
        for key in path[:-1]:
            node = node.get(key) or {}
        if node.get(path[-1], 0) is None:
            del node[path[-1]]
    return d


def _pruned(obj):
    """``obj`` without the keys whose value is None (an unset optional key is the default problem)."""
    if isinstance(obj, dict):
        return {k: _pruned(v) for k, v in obj.items() if v is not None}
    if isinstance(obj, list):
        return [_pruned(v) for v in obj]
    return obj


def _digest(part: dict) -> str:
    return hashlib.sha256(json.dumps(part, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def problem_hash_v1(cfg) -> str:
    """Version 1 (frozen; see the module docstring)."""
    d = _drop_unset(_before_the_deck(_before_the_load(cfg.model_dump(mode="json"))), AFTER_V1)
    d["method"].pop("n_trials", None)
    if d["method"]["name"] != "surrogate":
        for k in ("n_doe", "tolerance", "max_elasticity"):
            d["method"].pop(k, None)
    d["method"]["prescreen"] = cfg.prescreen()
    if d["method"]["name"] != "nsga2" or d["method"]["prescreen"] == 1:
        d["method"].pop("prescreen")
    part = {k: d[k] for k in (*PROBLEM_PARTS, "method")}
    part["seed"] = d["study"]["seed"]
    if d.get("robustness") is not None:
        part["robustness"] = d["robustness"]
    return _digest(part)


def problem_hash_v2(cfg) -> str:
    """Version 2 (frozen; see the module docstring)."""
    return _hash_v2_on(_before_the_deck(_before_the_load(cfg.model_dump(mode="json"))), cfg, 2)


def problem_hash_v3(cfg) -> str:
    """Version 3 (see the module docstring)."""
    return _hash_v2_on(_before_the_load(cfg.model_dump(mode="json")), cfg, 3)


def _hash_v2_on(d: dict, cfg, version: int) -> str:
    """Version 2's digest of the dumped config ``d``, labelled ``version``."""
    spec = cfg.method_spec()
    method = {"name": spec.name, **{k: getattr(spec, k) for k in METHOD_OPTIONS[spec.name]}}
    part = {k: _pruned(d[k]) for k in PROBLEM_PARTS}
    part.update(method=json.loads(json.dumps(method)), seed=d["study"]["seed"], robustness=d.get("robustness"),
                hash_version=version)
    return _digest(part)


HASHES = {1: problem_hash_v1, 2: problem_hash_v2, 3: problem_hash_v3}


def problem_hash(cfg, version: int = PROBLEM_HASH_VERSION) -> str:
    """The problem hash of a config by ``version``."""
    if version not in HASHES:
        raise ValueError(f"problem hash version {version!r} is unknown to this version of flipflow-opt "
                         f"(known: {sorted(HASHES)}); the study was stored by a newer one")
    return HASHES[version](cfg)


__all__ = ["HASHES", "PROBLEM_HASH_VERSION", "problem_hash"]
