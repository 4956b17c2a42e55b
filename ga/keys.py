"""An evaluation's key: its generation, candidate, run and attempt as one string (`g3-c41-a0`; a racing study's
later runs `g3-c41-r2-a0`), the name it has in every store, log and URL; candidate −1 is the defaults' baseline."""

from __future__ import annotations


def evaluation_key(generation: int, candidate: int, attempt: int, run: int = 0) -> str:
    """Run 0's key has no run part: a study without racing has one run per evaluation, keyed as before racing."""
    return f"g{generation}-c{candidate}-r{run}-a{attempt}" if run else f"g{generation}-c{candidate}-a{attempt}"
