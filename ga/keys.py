"""An evaluation's key: its generation, candidate and attempt as one string (`g3-c41-a0`), the name it has in
every store, log and URL; candidate −1 is the defaults' baseline."""

from __future__ import annotations


def evaluation_key(generation: int, candidate: int, attempt: int) -> str:
    return f"g{generation}-c{candidate}-a{attempt}"
