"""formation_env.keep_freed_memory: after it, memory freed is reused without page faults
(run in a child process: the setting lasts for the process)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

import formation_env

# Allocates, writes and frees a 48 MiB array (above glibc's largest mmap threshold, 32
# MiB) three times and counts the minor page faults of the last two.
CHILD = """
import json, resource, sys
import numpy as np
import formation_env
applied = formation_env.keep_freed_memory() if sys.argv[1] == "keep" else None
faults = []
for _ in range(3):
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    a = np.empty(48 << 20, np.uint8)
    a.fill(1)
    del a
    faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
print(json.dumps({"applied": applied, "faults": faults}))
"""


def _child(mode: str) -> dict:
    # glibc's own malloc settings, were they set for this run, would change the default.
    env = {k: v for k, v in os.environ.items() if k != "GLIBC_TUNABLES" and not k.startswith("MALLOC_")}
    r = subprocess.run([sys.executable, "-c", CHILD, mode], capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(formation_env.memory._glibc() is None, reason="needs glibc's malloc")
def test_memory_freed_is_reused_without_page_faults() -> None:
    default, kept = _child("default"), _child("keep")
    assert kept["applied"] is True
    # By default every block is mapped afresh and faults its pages in each time (at least
    # one fault per 2 MiB, were every page a huge page).
    assert min(default["faults"][1:]) >= 24, default
    assert max(kept["faults"][1:]) < 0.1 * min(default["faults"][1:]), (default, kept)


def test_it_is_exported_and_says_whether_it_applied() -> None:
    assert formation_env.keep_freed_memory is formation_env.memory.keep_freed_memory
    assert "keep_freed_memory" in formation_env.__all__
    expected = formation_env.memory._glibc() is not None
    r = subprocess.run([sys.executable, "-c", "import formation_env; print(formation_env.keep_freed_memory())"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == str(expected)
