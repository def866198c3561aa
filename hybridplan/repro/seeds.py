"""One ``seed`` per notebook, and the independent seeds of its random streams derived from it.

Every reproduction notebook with random instances takes one papermill
parameter, ``seed``, in its cell tagged ``parameters``; each random stream of
the notebook (its perturbed queries, its random scenes, a planner's seeds)
gets its own seed from :func:`derive_seeds`.  So ``papermill -p seed N``, or
``hybridplan reproduce --confirm N``, changes every random instance at once,
and two streams never share draws (``seed + 1`` for a second stream would:
the first stream of seed N + 1 is the second of seed N).

The derivation is numpy's :class:`~numpy.random.SeedSequence`, keyed by the
notebook's seed and by the stream's name, so a stream keeps its seed when
another stream is added or renamed.
"""

from __future__ import annotations

import zlib

import numpy as np

from ..checks import whole
from ..exceptions import ParameterError

__all__ = ["derive_seeds"]


def derive_seeds(seed: int, *streams: str) -> dict[str, int]:
    """Independent seeds, one per named random stream, from a notebook's one ``seed``.

    Parameters
    ----------
    seed : int
        The notebook's ``seed`` parameter (0 or more).
    *streams : str
        The names of the notebook's random streams ("shifted queries",
        "random scenes"); distinct and non-empty.

    Returns
    -------
    dict
        Stream name -> a seed in ``[0, 2**31)``, usable by
        :func:`numpy.random.default_rng`, :func:`hybridplan.sweep` and OMPL.

    Examples
    --------
    >>> s = derive_seeds(3, "shifted queries", "random scenes")
    >>> sorted(s) == ["random scenes", "shifted queries"] and s["shifted queries"] != s["random scenes"]
    True
    >>> derive_seeds(3, "shifted queries")["shifted queries"] == s["shifted queries"]  # by name, not position
    True
    >>> derive_seeds(4, "shifted queries") != derive_seeds(3, "shifted queries")
    True
    """
    seed = whole(seed, "seed", low=0)
    if not streams:
        raise ParameterError("derive_seeds needs at least one stream name")
    if any(not isinstance(s, str) or not s.strip() for s in streams):
        raise ParameterError(f"stream names must be non-empty strings, got {list(streams)!r}")
    if len(set(streams)) != len(streams):
        raise ParameterError(f"stream names must be distinct, got {list(streams)!r}")
    out = {}
    for name in streams:
        key = zlib.crc32(name.encode("utf-8"))  # stable across processes, unlike hash()
        state = np.random.SeedSequence(entropy=seed, spawn_key=(key,)).generate_state(1, dtype=np.uint32)[0]
        out[name] = int(state) >> 1
    return out
