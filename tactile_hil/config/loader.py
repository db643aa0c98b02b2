"""Load one YAML file into a pydantic model, or fail with file, key path and reason.

Every configuration kind (aircraft, scenario, FLC, layout, tactor model, X-Plane map)
is a :class:`StrictModel` subclass loaded through :func:`load_model`, so each kind of
mistake reads the same way::

    config/aircraft/c172p.yaml: limits.vne_kt: Input should be greater than 0
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ConfigDict, ValidationError

from tactile_hil.errors import ConfigError

# The repository's config/ folder; TACTILE_HIL_CONFIG points elsewhere (e.g. /etc/tactile-hil).
CONFIG_ROOT = Path(
    os.environ.get("TACTILE_HIL_CONFIG", Path(__file__).resolve().parents[2] / "config")
)

M = TypeVar("M", bound=BaseModel)


class StrictModel(BaseModel):
    """Base of every config model: unknown keys are errors (a typo never passes silently)."""

    model_config = ConfigDict(extra="forbid", frozen=True)


def config_path(kind: str, name: str) -> Path:
    """Resolve ``name`` of a config ``kind`` (a subfolder of config/) to a file path.

    ``name`` may be a bare name (``c172p``) or a path to a ``.yaml`` file.
    """
    candidate = Path(name)
    if candidate.suffix in (".yaml", ".yml") or candidate.is_file():
        return candidate
    return CONFIG_ROOT / kind / f"{name}.yaml"


def key_path(loc: tuple[int | str, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


def load_model(path: Path, model: type[M], overrides: dict[str, Any] | None = None) -> M:
    """Read ``path`` as YAML and validate it as ``model``.

    Raises ConfigError naming the file, the first offending key path and the reason.
    """
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(str(path), "", f"cannot read: {exc.strerror or exc}") from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else ""
        raise ConfigError(str(path), where, f"not valid YAML: {exc}") from exc
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(str(path), "", "top level must be a mapping of keys to values")
    if overrides:
        data = {**data, **overrides}
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        reason = first["msg"]
        if first["type"] == "extra_forbidden":
            reason = "unknown key (check the spelling against config/example.yaml)"
        raise ConfigError(str(path), key_path(tuple(first["loc"])), reason) from exc
