"""Typed, validated configuration: YAML files under config/, loaded into pydantic models."""

from tactile_hil.config.loader import CONFIG_ROOT, StrictModel, config_path, load_model

__all__ = ["CONFIG_ROOT", "StrictModel", "config_path", "load_model"]
