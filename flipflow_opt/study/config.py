"""Typed study configuration: TOML read into validated objects, errors with the key's path.

A study file has a ``[study]`` table whose ``kind`` selects the schema (registered by each study
module with :func:`register_study_kind`), a ``[machine]`` table with the physical design (defaults:
the paper's machine) and kind-specific tables. Unknown keys, wrong types and out-of-range values are
errors that name the key path, e.g. ``machine.body.k2x: ... (got -5.0)``; the physical ranges are
checked by the parameter dataclasses themselves, so config and code share one rule.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import re
import tomllib
import types
import typing
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from flipflow_opt._validation import ParameterError
from flipflow_opt.body.params import Exciter, FractionalShearParams, ScreenBody


class ConfigError(ValueError):
    """A study configuration that cannot be used; the message names the key path."""


#: a study name is one path component: letters, digits, ``_ . -``, not starting with ``.`` or ``-`` (so never
#: ``.`` or ``..``, never a hidden folder, never a separator): everything a study writes stays under ``--out``
STUDY_NAME_PATTERN = r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$"
STUDY_NAME_MAX = 100
MAX_TRIALS = 1_000_000  # the largest trial budget (method.n_trials, --n-trials)


def check_study_name(name: str, key: str = "study.name") -> str:
    """``name`` if it is a valid study name (one path component, :data:`STUDY_NAME_PATTERN`), else a
    :class:`ConfigError` naming ``key``."""
    if not isinstance(name, str) or len(name) > STUDY_NAME_MAX or not re.fullmatch(STUDY_NAME_PATTERN, name):
        raise config_error(key, name, f"a single path component of at most {STUDY_NAME_MAX} characters: letters, "
                           "digits, '_', '.', '-', not starting with '.' or '-' (no '/', no '..')")
    return name


class ConfigModel(BaseModel):
    """Base of every config table: unknown keys are errors, types are strict, values frozen."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class StudySection(ConfigModel):
    """``[study]``: what to run."""

    kind: str
    name: str | None = Field(default=None, pattern=STUDY_NAME_PATTERN, max_length=STUDY_NAME_MAX)
    description: str = ""
    seed: int = Field(default=0, ge=0)


class FractionalShearConfig(ConfigModel):
    """``[machine.body.shear_x]``: a fractional x shear spring (see FractionalShearParams)."""

    C: float
    beta: float
    band_hz: list[float] = Field(default=[0.01, 1000.0], min_length=2, max_length=2)
    order: int = 5
    reference_hz: float = 13.0

    def build(self) -> FractionalShearParams:
        """The parameter dataclass (validates ranges)."""
        return FractionalShearParams(C=self.C, beta=self.beta, band_hz=tuple(self.band_hz), order=self.order,
                                     reference_hz=self.reference_hz)


class BodyConfig(ConfigModel):
    """``[machine.body]``: overrides of :meth:`ScreenBody.from_paper` (same names, same ties)."""

    m1: float | None = None
    m2: float | None = None
    k1x: float | None = None
    k1y: float | None = None
    k2x: float | None = None
    k2y: float | None = None
    xi_x: float | None = None
    z_x: float | None = None
    xi_y: float | None = None
    z_y: float | None = None
    shear_x: FractionalShearConfig | None = None

    def build(self) -> ScreenBody:
        """The :class:`ScreenBody` (raises ParameterError with the field name)."""
        kw = {k: v for k, v in self if v is not None and k != "shear_x"}
        if self.shear_x is not None:
            try:
                kw["shear_x"] = self.shear_x.build()
            except ParameterError as err:
                raise err.prefixed("shear_x") from None
        return ScreenBody.from_paper(**kw)


class ExciterConfig(ConfigModel):
    """``[machine.exciter]``: eccentric moment ``m0e`` [kg·m] or constant force ``force_n`` [N]."""

    m0e: float | None = None
    force_n: float | None = None

    def build(self) -> Exciter:
        """The :class:`Exciter` (raises ParameterError with the field name)."""
        return Exciter(m0e=self.m0e, force_n=self.force_n)


class ClampConfig(ConfigModel):
    """``[machine.panel.left_clamp]`` / ``right_clamp``: how a panel end is held (see ``Clamp``)."""

    angle_deg: float = 0.0
    rotational_stiffness: float | None = None  # [N·m/rad per m of width]; absent: rigid

    def build(self):
        """The panel's ``Clamp`` (raises ParameterError with the field name)."""
        import math

        from flipflow_opt.panel.spec import Clamp

        k = math.inf if self.rotational_stiffness is None else self.rotational_stiffness
        return Clamp(angle_deg=self.angle_deg, rotational_stiffness=k)


def _moved_keys(data, moved: dict):
    """A config table's keys that moved to another table: one message naming the new place."""
    if isinstance(data, dict):
        for old, new in moved.items():
            if old in data:
                raise ValueError(f"{old} moved to {new}")
    return data


class FatigueConfig(ConfigModel):
    """``[machine.panel.fatigue]``: the elastomer's stress-life curve (see ``Fatigue``; the defaults are an
    assumption, and every report says so until ``source`` names a test)."""

    strength_coefficient_pa: float | None = None
    exponent: float | None = None
    mean_stress: Literal["none", "goodman"] | None = None
    ultimate_strength_pa: float | None = None
    source: str | None = None

    def build(self):
        """The panel's ``Fatigue`` (raises ParameterError with the field name)."""
        from flipflow_opt.panel.fatigue import Fatigue

        return Fatigue(**{k: v for k, v in self if v is not None})


class PanelConfig(ConfigModel):
    """``[machine.panel]``: overrides of :class:`PanelSpec` (defaults: ``Design.from_paper()``'s panel)."""

    @model_validator(mode="before")
    @classmethod
    def _moved(cls, data):
        return _moved_keys(data, {"width_m": "[machine.deck] width_m (the panels' width is the deck's)",
                                  "pressure_pa": "[machine.load] pressure_pa (the material is the load's)"})

    span_m: float | None = None
    thickness_m: float | None = None
    slack_m: float | None = None
    n_elements: int | Literal["auto"] | None = None
    gravity_m_s2: float | None = None
    incline_deg: float | None = None
    loss_factor: float | None = None
    carrier_damping_ratio: float | None = None
    damping_ref_hz: float | None = None
    bending: bool | None = None
    left_clamp: ClampConfig | None = None
    right_clamp: ClampConfig | None = None
    fatigue: FatigueConfig | None = None
    accelerometer_hz: float | None = None
    gross_motion_hz: float | None = None

    def overrides(self) -> dict:
        """The fields that are set (clamp and fatigue tables as ``Clamp`` and ``Fatigue`` objects)."""
        out = {k: v for k, v in self if v is not None}
        for name in ("left_clamp", "right_clamp", "fatigue"):
            if name in out:
                try:
                    out[name] = out[name].build()
                except ParameterError as err:
                    raise err.prefixed(name) from None
        return out


class SolverConfig(ConfigModel):
    """``[machine.solver]``: overrides of the panel's :class:`SolverSettings`."""

    @model_validator(mode="before")
    @classmethod
    def _moved(cls, data):
        return _moved_keys(data, {"window_periods": "max_cycles (the window grows within the budget until its "
                                                    "interval is within ci_half_width)"})

    formulation: Literal["explicit", "imex"] | None = None
    imex_lag_tol: float | None = None
    safety: float | None = None
    ramp_cycles: float | None = None
    min_cycles: int | None = None
    max_cycles: int | None = None
    steady_tol: float | None = None
    confirm: int | None = None
    max_period: int | None = None
    window_percentile: float | None = None
    ci_half_width: float | None = None
    unsettled_half_width: float | None = None
    ci_figures: list[str] | None = None
    bootstrap_seed: int | None = None
    twin_periods: int | None = None
    twin_perturbation_m: float | None = None
    twin_growth: float | None = None
    start_perturbation_m: float | None = None
    filter_hz: float | None = None
    filter_order: int | None = None
    record_hz: float | None = None
    n_cycles: int | None = None

    def overrides(self) -> dict:
        """The fields that are set."""
        return {k: v for k, v in self if v is not None}


class DeckConfig(ConfigModel):
    """``[machine.deck]``: overrides of :class:`~flipflow_opt.deck.Deck` (the panels on the machine)."""

    n_panels: int | None = None
    width_m: float | None = None
    pattern: Literal["alternate", "fixed_to_floating", "floating_to_fixed"] | None = None
    lump_mass: bool | None = None

    def overrides(self) -> dict:
        """The fields that are set."""
        return {k: v for k, v in self if v is not None}


#: the keys of ``[machine.load]``'s feed rate (:meth:`~flipflow_opt.panel.load.Load.from_capacity`): all three or
#: none
LOAD_FEED_KEYS = ("capacity_t_h", "screen_area_m2", "residence_s")


class LoadConfig(ConfigModel):
    """``[machine.load]``: the material on the panel, overrides of :class:`~flipflow_opt.panel.load.Load`
    (``model`` "pressure" — the paper's eq 27, the default —, "bed" or "none")."""

    model: Literal["pressure", "bed", "none"] | None = None
    pressure_pa: float | None = None
    mass_kg_m2: float | None = None
    restitution: float | None = None
    bulk_density_kg_m3: float | None = None
    capacity_t_h: float | None = None
    screen_area_m2: float | None = None
    residence_s: float | None = None

    @model_validator(mode="after")
    def _feed(self):
        given = [k for k in LOAD_FEED_KEYS if getattr(self, k) is not None]
        if given and len(given) < 3:
            missing = [k for k in LOAD_FEED_KEYS if k not in given]
            raise ValueError(f"{', '.join(missing)}: required with {', '.join(given)} (a feed rate needs all of "
                             f"{', '.join(LOAD_FEED_KEYS)})")
        if given and (self.pressure_pa is not None or self.mass_kg_m2 is not None):
            raise ValueError("pressure_pa and mass_kg_m2 come from the feed rate (capacity_t_h, screen_area_m2, "
                             "residence_s): give one or the other")
        return self

    def overrides(self) -> dict:
        """The fields that are set (a feed rate as its pressure and mass)."""
        return {k: v for k, v in self if v is not None and k not in LOAD_FEED_KEYS}

    def build(self):
        """The :class:`~flipflow_opt.panel.load.Load` of the table."""
        from flipflow_opt.panel.load import Load

        if self.capacity_t_h is None:
            return Load(**self.overrides())
        kw = self.overrides()
        return Load.from_capacity(self.capacity_t_h, self.screen_area_m2, self.residence_s,
                                  model=kw.pop("model", "bed"), **kw)


class StartupConfig(ConfigModel):
    """``[machine.startup]``: overrides of :class:`~flipflow_opt.pipeline.design.StartupSettings` (the start-up
    sweep; ``with_panels`` adds the coupled run-up's metrics)."""

    ramp_rate_hz_s: float | None = Field(default=None, gt=0.0)
    rel_band: float | None = Field(default=None, gt=0.0)
    enabled: bool | None = None
    with_panels: bool | None = None

    def overrides(self) -> dict:
        """The fields that are set."""
        return {k: v for k, v in self if v is not None}


class MachineConfig(ConfigModel):
    """``[machine]``: the physical design; defaults are the paper's machine (``Design.from_paper()``:
    Table 2, ξ = 0.1, z = 10 at the steady working condition, the calibrated panel and exciter)."""

    body: BodyConfig = BodyConfig()
    exciter: ExciterConfig | None = None
    panel: PanelConfig = PanelConfig()
    solver: SolverConfig = SolverConfig()
    deck: DeckConfig = DeckConfig()
    load: LoadConfig | None = None
    operating_hz: float | None = Field(default=None, gt=0.0)
    coupling: Literal["one-way", "two-way"] | None = None
    startup: StartupConfig | None = None

    @model_validator(mode="before")
    @classmethod
    def _moved(cls, data):
        return _moved_keys(data, {"lump_panel_mass": "[machine.deck] lump_mass"})

    def build_body(self) -> ScreenBody:
        """The screen body of this machine."""
        return self.body.build()

    def build_exciter(self) -> Exciter | None:
        """The exciter, or None when the study calibrates it."""
        return self.exciter.build() if self.exciter is not None else None

    def build_design(self, body_defaults: dict | None = None):
        """The :class:`~flipflow_opt.pipeline.Design` of this machine: ``Design.from_paper()`` with the
        configured overrides (``body_defaults`` are body fields used unless the config sets them)."""
        import dataclasses

        from flipflow_opt.panel.solver import SolverSettings
        from flipflow_opt.pipeline.design import Design

        base = Design.from_paper()
        body_kw = dict(body_defaults if body_defaults is not None else {"xi_x": 0.1, "z_x": 10.0})
        body_kw.update({k: v for k, v in self.body if v is not None and k != "shear_x"})
        if self.body.shear_x is not None:
            body_kw["shear_x"] = with_key_prefix("machine.body.shear_x", self.body.shear_x.build)
            if self.body.xi_x is None:  # the fractional spring's damping replaces xi_x
                body_kw.pop("xi_x", None)
        body = with_key_prefix("machine.body", lambda: ScreenBody.from_paper(**body_kw))
        exciter = self.build_exciter() or base.exciter
        panel = with_key_prefix("machine.panel", lambda: dataclasses.replace(base.panel, **self.panel.overrides()))
        solver = with_key_prefix("machine.solver", lambda: SolverSettings(**self.solver.overrides()))
        from flipflow_opt.deck.spec import Deck

        deck = with_key_prefix("machine.deck", lambda: Deck(**self.deck.overrides()))
        kw = {"body": body, "exciter": exciter, "panel": panel, "solver": solver, "deck": deck}
        if self.operating_hz is not None:
            kw["operating_hz"] = self.operating_hz
        if self.coupling is not None:
            kw["coupling"] = self.coupling
        if self.load is not None:
            kw["load"] = with_key_prefix("machine.load", self.load.build)
        if self.startup is not None:
            from flipflow_opt.pipeline.design import StartupSettings

            kw["startup"] = with_key_prefix("machine.startup", lambda: StartupSettings(**self.startup.overrides()))
        return with_key_prefix("machine", lambda: dataclasses.replace(base, **kw))


class StudyConfig(ConfigModel):
    """Base schema of every study kind."""

    study: StudySection
    machine: MachineConfig = MachineConfig()

    def check_physics(self) -> None:
        """Build the physical objects once so that range errors surface before any computation."""
        with_key_prefix("machine.body", self.machine.build_body)
        with_key_prefix("machine.exciter", self.machine.build_exciter)

    def config_hash(self) -> str:
        """SHA-256 of the canonical JSON of the validated config (defaults filled in)."""
        text = json.dumps(self.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


def config_error(key: str, value, allowed: str) -> ConfigError:
    """A :class:`ConfigError` for ``key`` with its bad ``value`` and the ``allowed`` range."""
    return ConfigError(f"{key}: {value!r} is invalid: must be {allowed}")


def require_xi_sweepable(design, key: str = "machine.body.shear_x") -> None:
    """A study that sweeps the x damping ratio needs a Kelvin–Voigt x shear spring (a fractional one has no ξ)."""
    if design.body.shear_x is not None:
        raise config_error(key, "fractional", "absent for ξ/z sweeps (its damping is not a ξ input)")


def with_key_prefix(prefix: str, fn: Callable):
    try:
        return fn()
    except ParameterError as err:
        raise config_error(f"{prefix}.{err.field}", err.value, err.allowed) from None


@dataclass(frozen=True)
class StudyKind:
    """A registered study kind: its config schema and its runner ``run(config, out_dir, progress)``."""

    name: str
    config_cls: type
    run: Callable


_KINDS: dict[str, StudyKind] = {}


def register_study_kind(name: str, config_cls: type, run: Callable) -> None:
    """Register a study kind (called by each study module at import)."""
    _KINDS[name] = StudyKind(name, config_cls, run)


def study_kinds() -> dict[str, StudyKind]:
    """The registered study kinds by name."""
    import flipflow_opt.study.kinds  # noqa: F401  (registers the built-in kinds)

    return dict(_KINDS)


def _descend(t, part):
    """The type reached from type ``t`` by one config key or list index ``part`` (None if unknown)."""
    origin, args = typing.get_origin(t), typing.get_args(t)
    if origin in (typing.Union, types.UnionType):
        for a in args:
            found = _descend(a, part)
            if found is not None:
                return found
        return None
    if origin in (list, tuple) and isinstance(part, int):
        return args[0] if args else None
    if origin is dict:
        return args[1] if len(args) == 2 else None
    if isinstance(t, type) and issubclass(t, BaseModel) and not isinstance(part, int):
        f = t.model_fields.get(part)
        return f.annotation if f is not None else None
    return None


def _models(t):
    """The config tables (pydantic models) a type may be."""
    if isinstance(t, type) and issubclass(t, BaseModel):
        return [t]
    return [m for a in typing.get_args(t) for m in _models(a)]


def did_you_mean(schema: type, loc: tuple) -> str:
    """``"; did you mean 'seed'?"`` for an unknown key at ``loc`` of ``schema``, or ""."""
    t = schema
    for part in loc[:-1]:
        t = _descend(t, part)
        if t is None:
            return ""
    keys = [k for m in _models(t) for k in m.model_fields]
    close = difflib.get_close_matches(str(loc[-1]), keys, n=2, cutoff=0.6)
    return f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""


def format_validation_error(err: ValidationError, schema: type | None = None) -> list[str]:
    """One line per pydantic error: ``key.path: message (got value)``, without pydantic's prefixes; an
    unknown key gets the closest known keys of its table (``schema``: the config class)."""
    lines = []
    for e in err.errors():
        loc = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in e["loc"]).lstrip(".")
        msg = e["msg"]
        if e["type"] == "extra_forbidden":
            msg = "unknown key" + (did_you_mean(schema, e["loc"]) if schema is not None else "")
        elif e["type"] == "missing":
            msg = "required key is missing"
        elif e["type"] == "value_error":
            msg = msg.removeprefix("Value error, ")
        table = isinstance(e.get("input"), dict)  # a table's own check: its keys are in the message
        got = "" if e["type"] == "missing" or table else f" (got {e['input']!r})"
        lines.append(f"{loc}: {msg}{got}")
    return lines


def parse_config(data: dict, source: str = "<config>") -> StudyConfig:
    """Validate a config mapping into the schema of its ``study.kind``; raises :class:`ConfigError`."""
    kinds = study_kinds()
    study = data.get("study") if isinstance(data, dict) else None
    if not isinstance(study, dict) or "kind" not in study:
        raise ConfigError(f"{source}: study.kind: required key is missing (one of {sorted(kinds)})")
    kind = study["kind"]
    if kind not in kinds:
        raise ConfigError(f"{source}: study.kind: unknown study kind {kind!r} (one of {sorted(kinds)})")
    try:
        cfg = kinds[kind].config_cls.model_validate(data)
    except ValidationError as err:
        lines = format_validation_error(err, kinds[kind].config_cls)
        more = f" (and {len(lines) - 1} more: {'; '.join(lines[1:])})" if len(lines) > 1 else ""
        raise ConfigError(f"{source}: {lines[0]}{more}") from None
    try:
        cfg.check_physics()
    except ConfigError as err:
        raise ConfigError(f"{source}: {err}") from None
    return cfg


def load_config(path: str | Path) -> StudyConfig:
    """Read a TOML study file and validate it; raises :class:`ConfigError` with the key path."""
    p = Path(path)
    if p.is_dir():
        raise ConfigError(f"{p}: is a directory, not a config file (give a TOML file, e.g. studies/quickstart.toml)")
    if not p.is_file():
        raise ConfigError(f"{p}: no such config file")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{p}: not valid TOML: {err}") from None
    except UnicodeDecodeError as err:
        raise ConfigError(f"{p}: not a UTF-8 text file: {err}") from None
    return parse_config(data, str(p))
