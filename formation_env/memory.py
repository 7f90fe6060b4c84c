"""Process memory settings that speed up training loops which allocate a large batch of
fresh tensors at every call (TorchRL's ``rollout`` and ``Collector`` without reuse)."""

from __future__ import annotations

import ctypes
import sys

# mallopt's parameter numbers (glibc's malloc.h).
_M_TRIM_THRESHOLD = -1
_M_MMAP_MAX = -4
# Free memory beyond this is still handed back (2 GiB, the largest int; -1 would never
# hand any back).
_TRIM_ABOVE = 2**31 - 1


def _glibc() -> ctypes.CDLL | None:
    if not sys.platform.startswith("linux"):
        return None
    libc = ctypes.CDLL(None)
    if not hasattr(libc, "gnu_get_libc_version"):  # musl or another C library
        return None
    libc.mallopt.argtypes, libc.mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    return libc


def keep_freed_memory() -> bool:
    """Tells glibc's ``malloc`` to keep the memory this process frees for its next
    allocations: the main thread's heap maps no block straight from the kernel and gives
    freed memory back only beyond 2 GiB free. A trajectory freed is then reused by the
    next one without page faults, which made TorchRL's default ``rollout`` 1.4–1.8×
    faster in the benchmark run of docs/performance.md. The same as starting the process with
    ``GLIBC_TUNABLES=glibc.malloc.mmap_max=0:glibc.malloc.trim_threshold=2147483647``,
    from the call on.

    The process then keeps the most memory it has held. Applies to the whole process
    until it exits, but not to processes it starts (e.g. a collector's workers: call it
    in each). A thread other than the main one still maps blocks above 64 MiB (its own
    heaps' limit) from the kernel. Returns True if applied, False (changing nothing)
    where the C library is not glibc (macOS, Windows, musl).
    """
    libc = _glibc()
    if libc is None:
        return False
    # mallopt returns 1 on success; both are plain settings glibc always accepts.
    ok = libc.mallopt(_M_MMAP_MAX, 0) == 1 and libc.mallopt(_M_TRIM_THRESHOLD, _TRIM_ABOVE) == 1
    if not ok:  # pragma: no cover - glibc accepts both
        raise OSError("mallopt refused M_MMAP_MAX = 0 or M_TRIM_THRESHOLD = 2**31 - 1")
    return True
