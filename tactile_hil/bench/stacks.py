"""Top entries of a py-spy profile: ``python -m tactile_hil.bench.stacks FILE [options]``.

``py-spy record -f raw`` writes collapsed stacks, one line per distinct stack: frames from
the outermost to the innermost, separated by ``;``, then a space and the sample count. This
prints the functions with the most samples, by their own time (innermost frame) and with
their callees (anywhere in the stack: the project's own functions only), as shares of the
busy samples. Line numbers are
dropped, so a function's lines add up. Samples whose innermost frame waits (the event
loop's select, an idle worker thread) are not busy and are left out.
``--only TEXT`` keeps the stacks that contain TEXT, ``--without TEXT`` drops them (with
``--subprocesses`` a child's stacks sit under its parent's process frame).
docs/performance.md holds the profiles this printed, before and after each change.
"""

from __future__ import annotations

import argparse
import re
from collections import Counter
from collections.abc import Iterable

WAITING = ("EpollSelector.select", "select (selectors.py)", "_worker (concurrent", "wait (")
_LINE = re.compile(r":\d+\)")


def top(
    lines: Iterable[str], only: str = "", without: str = ""
) -> tuple[int, Counter[str], Counter[str]]:
    """(busy samples, samples per function as the innermost frame, per function anywhere)."""
    own: Counter[str] = Counter()
    anywhere: Counter[str] = Counter()
    busy = 0
    for line in lines:
        stack, _, count = line.rstrip("\n").rpartition(" ")
        if not stack or (only and only not in stack) or (without and without in stack):
            continue
        frames = [_LINE.sub(")", frame) for frame in stack.split(";")]
        if frames[-1].startswith(WAITING):
            continue
        n = int(count)
        busy += n
        own[frames[-1]] += n
        for frame in set(frames):
            if "tactile_hil/" in frame:
                anywhere[frame] += n
    return busy, own, anywhere


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="stacks")
    parser.add_argument("file")
    parser.add_argument("--top", type=int, default=12)
    parser.add_argument("--only", default="")
    parser.add_argument("--without", default="")
    args = parser.parse_args(argv)
    with open(args.file, encoding="utf-8") as f:
        busy, own, anywhere = top(f, args.only, args.without)
    print(f"{busy} busy samples")
    for title, counts in (("own time", own), ("with callees", anywhere)):
        print(f"-- {title}")
        for name, n in counts.most_common(args.top):
            print(f"{100.0 * n / max(busy, 1):5.1f} %  {name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
