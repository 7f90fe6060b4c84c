"""Round-robin passes over benchmark rows, each row in its own process, keeping each
row's fastest pass: on a shared machine other jobs only ever slow a pass down."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any


def best_of(names: list[str], repeat: int, run: Callable[[str], dict[str, Any]], rate: str) -> dict[str, dict[str, Any]]:
    """`run(name)` for every name, `repeat` times round-robin; per name the result with the
    highest `rate` (a result without it, a skip or a failure, is kept only if none has it)."""
    best: dict[str, dict[str, Any]] = {}
    for _ in range(max(1, repeat)):
        for name in names:
            r = run(name)
            kept = best.get(name)
            if kept is None or (rate in r and (rate not in kept or r[rate] > kept[rate])):
                best[name] = r
            print(f"  {name}: {r.get(rate, r.get('skipped') or r.get('failed'))}", file=sys.stderr)
    return best
