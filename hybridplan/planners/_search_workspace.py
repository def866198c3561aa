"""Per-thread search buffers of the grid A* and jump point search kernels (:mod:`._search_kernel`), reused across
queries so a query allocates and clears nothing of the map's size."""

from __future__ import annotations

import threading

import numpy as np

from ..exceptions import ParameterError
from ._search_kernel import N_BUCKETS, TAG_STRIDE


class Workspace:
    """Per-thread search arrays for one state count, reused across queries."""

    def __init__(self, n_states):
        if n_states >= 2**31:
            raise ParameterError(f"the search would have {n_states} states; at most 2**31 - 1 are supported")
        self.g = np.empty(n_states, dtype=np.float64)
        self.parent = np.empty(n_states, dtype=np.int32)
        self.stamp = np.zeros(n_states, dtype=np.int32)
        self.came = np.empty(n_states, dtype=np.int8)  # arrival direction (jump point search)
        cap = min(n_states, 1 << 14) + 16
        self.heap_key = np.empty(cap, dtype=np.float64)
        self.heap_state = np.empty(cap, dtype=np.int32)
        self.cur = 0
        self.scanned = np.zeros(1, dtype=np.int64)  # cells walked by jump point search's jumps
        # the bucketed open list's cell tags and entry pool (bucket_astar_kernel)
        self.tag = np.zeros(n_states, dtype=np.int32)
        self.base = 0
        pool = min(n_states, 1 << 16) + 16
        self.e_state = np.empty(pool, dtype=np.int32)
        self.e_g = np.empty(pool, dtype=np.float64)
        self.e_next = np.empty(pool, dtype=np.int32)
        self.head = np.empty(N_BUCKETS, dtype=np.int32)

    def grow_heap(self):
        self.heap_key = np.concatenate((self.heap_key, np.empty_like(self.heap_key)))
        self.heap_state = np.concatenate((self.heap_state, np.empty_like(self.heap_state)))

    def grow_pool(self):
        self.e_state = np.concatenate((self.e_state, np.empty_like(self.e_state)))
        self.e_g = np.concatenate((self.e_g, np.empty_like(self.e_g)))
        self.e_next = np.concatenate((self.e_next, np.empty_like(self.e_next)))

    def next_base(self):
        self.base += TAG_STRIDE
        if self.base >= 2**31 - TAG_STRIDE:
            self.tag[:] = 0
            self.base = TAG_STRIDE
        return self.base

    def next_stamp(self):
        self.cur += 1
        if self.cur >= 2**31 - 1:
            self.stamp[:] = 0
            self.cur = 1
        return self.cur


_local = threading.local()


def workspace(n_states) -> Workspace:
    cache = getattr(_local, "ws", None)
    if cache is None:
        cache = _local.ws = {}
    ws = cache.get(n_states)
    if ws is None:
        if len(cache) >= 4:
            cache.clear()
        ws = cache[n_states] = Workspace(n_states)
    return ws

