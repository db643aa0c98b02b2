"""What the header generators in tools/ share: write the lines, run from the command line.

Standard library only: the generators run before any venv exists.
"""

from __future__ import annotations

import sys
from collections.abc import Callable


def write_lines(dst: str, lines: list[str]) -> None:
    with open(dst, "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines))


def run(main: Callable[[str, str], None], usage: str | None) -> None:
    """``SCRIPT IN OUT``: call ``main(IN, OUT)``, or exit with the usage."""
    if len(sys.argv) != 3:
        raise SystemExit(usage)
    main(sys.argv[1], sys.argv[2])
