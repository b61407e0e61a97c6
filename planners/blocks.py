"""Large batches on a thread pool: a function over equal blocks of the queries, each block
writing its slice of the outputs in place.

:mod:`planners.batch` runs its array code through :func:`map_blocks`. numpy releases the
GIL inside each array call, so the calling thread and ``WORKERS - 1`` pool threads compute
blocks side by side. The pool is made on first use, shared by every caller (and thread),
and made anew in a forked child, which has the parent's pool object but not its threads.
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor
from typing import Callable, Sequence

import numpy as np

BLOCK = 32768  # queries per block of a large batch: its working arrays stay in a core's L2
SPLIT = 32768  # a batch of more queries is split, into two blocks at least
WORKERS = max(1, min(4, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)))
_pool = None


def map_blocks(func: Callable, s: np.ndarray, g: np.ndarray, r: np.ndarray, outs: Sequence[np.ndarray]) -> None:
    """``func(s, g, r, outs)`` over blocks of the queries (the rows of ``s``, ``g``, ``r``),
    each writing its slice of the output arrays ``outs``: the calling thread and ``WORKERS
    - 1`` pool threads take the next block from a shared queue until none is left.

    Blocks are equal, at most ``BLOCK`` queries and at least two of them (a batch of up
    to ``SPLIT`` queries is one call). Each array call releases and retakes the GIL: with
    smaller blocks the threads queue for it instead of computing side by side, and larger
    ones leave the caches. The caller computes too and waits only for the blocks a pool
    thread has taken, so a thread woken late (or busy with another caller's blocks, or
    missing in a forked child) takes fewer blocks instead of holding up the call. Every block
    is computed; the first error is raised once all are done.
    """
    global _pool
    m = s.shape[0]
    if m <= SPLIT or WORKERS == 1:
        func(s, g, r, outs)
        return
    if _pool is None:
        _pool = ThreadPoolExecutor(max_workers=WORKERS - 1)
    blocks = max(2, -(-m // BLOCK))
    size = -(-m // blocks)
    left = iter(range(0, m, size))
    done = threading.Condition()
    busy, errors = [0], []

    def run() -> None:
        while True:
            with done:
                k = next(left, None)
                if k is None:
                    return
                busy[0] += 1
            part = slice(k, k + size)
            try:
                func(s[part], g[part], r[part], [out[part] for out in outs])
            except BaseException as exc:  # raised in the caller, after the other blocks
                errors.append(exc)
            finally:
                with done:
                    busy[0] -= 1
                    done.notify_all()

    for _ in range(min(WORKERS, blocks) - 1):
        _pool.submit(run)
    run()
    with done:
        done.wait_for(lambda: busy[0] == 0)
    if errors:
        raise errors[0]


def _forget_pool() -> None:  # a forked child has the pool object but not its threads
    global _pool
    _pool = None


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_pool)
