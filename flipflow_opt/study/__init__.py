"""Studies from config: typed schema, runners, outputs and provenance, and the ``flipflow`` CLI."""

from flipflow_opt.study.config import ConfigError, StudyConfig, load_config, parse_config, register_study_kind

__all__ = ["ConfigError", "StudyConfig", "load_config", "parse_config", "register_study_kind"]
