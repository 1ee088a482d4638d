"""JSON round trip of the fitted regression models.

:meth:`RegressionModel.to_json` writes strict JSON (non-finite numbers as the strings ``"inf"``,
``"-inf"``, ``"nan"``) with the fields ``format``, ``version``, ``model`` (a key of :data:`MODELS`),
``params``, ``covariance``, ``correlation``, ``n``, ``rss``, ``tss``, ``domain`` and ``flags``;
:meth:`RegressionModel.from_json` and :func:`model_from_json` rebuild the same model exactly.
"""

from __future__ import annotations

import json
import math

from surrogates._checks import _short
from surrogates.errors import SurrogateError
from surrogates.regression.base import RegressionModel
from surrogates.regression.forms import _model_class

__all__ = ["JSON_FORMAT", "JSON_VERSION", "from_json", "model_from_json", "to_json"]

JSON_FORMAT = "surrogates.regression"
JSON_VERSION = 1


def _json_float(v: float) -> float | str:
    v = float(v)
    return v if math.isfinite(v) else repr(v)  # 'inf', '-inf', 'nan': strict JSON has no such numbers


def _from_json_float(field: str, v: object) -> float:
    if isinstance(v, str) and v in ("inf", "-inf", "nan"):
        return float(v)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise SurrogateError(f"{field} = {v!r} is invalid: must be a number")
    return float(v)


def _parse_json(text: str) -> dict:
    if not isinstance(text, (str, bytes, bytearray)):
        raise SurrogateError(f"text = {_short(text)} is invalid: must be JSON text")
    try:
        record = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SurrogateError(f"text is invalid: not JSON ({exc})") from None
    if not isinstance(record, dict):
        raise SurrogateError(f"text = {_short(text)} is invalid: must hold a JSON object")
    if record.get("format", JSON_FORMAT) != JSON_FORMAT or record.get("version", JSON_VERSION) != JSON_VERSION:
        raise SurrogateError(
            f"format/version = {record.get('format')!r}/{record.get('version')!r} is invalid: "
            f"expected {JSON_FORMAT!r}/{JSON_VERSION}"
        )
    return record


def to_json(model: RegressionModel) -> str:
    """The text of :meth:`RegressionModel.to_json`."""
    record = {
        "format": JSON_FORMAT,
        "version": JSON_VERSION,
        "model": model.name,
        "params": {k: _json_float(v) for k, v in model.params.items()},
        "covariance": [[_json_float(v) for v in row] for row in model.covariance],
        "correlation": [[_json_float(v) for v in row] for row in model.correlation],
        "n": model.n,
        "rss": _json_float(model.rss),
        "tss": _json_float(model.tss),
        "domain": [_json_float(v) for v in model.domain],
        "flags": model.flags,
    }
    return json.dumps(record, allow_nan=False)


def from_json(cls: type[RegressionModel], text: str) -> RegressionModel:
    """The model of :meth:`RegressionModel.from_json` called on ``cls`` (dispatching on the base class)."""
    record = _parse_json(text)
    if cls is RegressionModel:
        return _from_record(_model_class(record.get("model"), "model"), record)
    if record.get("model") != cls.name:
        raise SurrogateError(
            f"model = {record.get('model')!r} is invalid for {cls.name}.from_json: use model_from_json"
        )
    return _from_record(cls, record)


def _from_record(cls: type[RegressionModel], record: dict) -> RegressionModel:
    params = record.get("params")
    if not isinstance(params, dict) or set(params) != set(cls.param_names):
        raise SurrogateError(f"params = {params!r} is invalid: must hold exactly {list(cls.param_names)}")
    try:
        matrix = {k: [[_from_json_float(k, v) for v in row] for row in record[k]]
                  for k in ("covariance", "correlation")}
        return cls(
            coefficients=tuple(_from_json_float(f"params.{k}", params[k]) for k in cls.param_names),
            covariance=matrix["covariance"],
            correlation=matrix["correlation"],
            n=record["n"],
            rss=_from_json_float("rss", record["rss"]),
            tss=_from_json_float("tss", record["tss"]),
            domain=tuple(_from_json_float("domain", v) for v in record["domain"]),
            _flags=tuple(record.get("flags", ())),
        )
    except (KeyError, TypeError) as exc:
        raise SurrogateError(f"text is invalid: a {cls.name} record needs {exc}") from None


def model_from_json(text: str) -> RegressionModel:
    """Rebuild a fitted model from :meth:`RegressionModel.to_json` text, dispatching on its ``"model"`` field."""
    record = _parse_json(text)
    return _from_record(_model_class(record.get("model"), "model"), record)
