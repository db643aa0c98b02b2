"""The project's error tree, chosen by what the caller does about it.

Hot paths (packet decoding, frame parsing) never raise these: they drop and count.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator


class TactileHilError(Exception):
    """Root of every error this project raises on purpose."""


class ConfigError(TactileHilError):
    """A configuration file is missing, unreadable or invalid: nothing starts.

    The message names the file, the key path and the reason.
    """

    def __init__(self, path: str, key: str, reason: str) -> None:
        self.path = path
        self.key = key
        self.reason = reason
        where = f"{path}: {key}" if key else path
        super().__init__(f"{where}: {reason}")


class TransportUnavailable(TactileHilError):
    """A port, socket or peer cannot be opened (yet): retry with backoff."""


class LinkLost(TactileHilError):
    """An established link went away (device unplugged, peer closed, stream silent)."""


class ProtocolError(TactileHilError):
    """A peer speaks the protocol wrongly in a way that counting cannot absorb."""


@contextlib.contextmanager
def compiled(module: str) -> Iterator[None]:
    """Around the import of the compiled core ``module`` (a dotted name): a checkout whose
    extension was never built, or is stale, gets an ImportError that says how to build it."""
    try:
        yield
    except ImportError as exc:
        source = module.replace(".", "/") + ".c"
        raise ImportError(
            f"{module} is not built: run `make .venv/.installed` (or `pip install -e .`) "
            f"to compile {source}"
        ) from exc
