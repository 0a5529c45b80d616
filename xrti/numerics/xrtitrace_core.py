"""The trace family's numeric core (core/xrtitrace.c through ctypes): the walk the Spike plugin runs,
with the steps it took per ray (what the rtitrace_step cycle rows charge)."""
from __future__ import annotations

import ctypes
from functools import cache

import numpy as np

from . import core
from .xrti2_core import NODE_WORDS, RAY_WORDS, STATE_WORDS, TRIANGLE_WORDS, _rows, triangle_exit_names

HIT, INCOMPLETE = 1, 2  # x[rd] bits (core/xrtitrace.h)


@cache
def _tally_dtype() -> np.dtype:
    return np.dtype([("nodes", np.uint32), ("pops", np.uint32),
                     ("triangle_exits", np.uint32, len(triangle_exit_names())), ("max_depth", np.uint32)])


@cache
def _lib() -> ctypes.CDLL:
    lib = core._lib()
    lib.xrtitrace_batch.argtypes = [ctypes.c_ulong, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int,
                                    ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    return lib


def walk_batch(rays, nodes, triangles, any_hit: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each ray (after its own rtray.s) through the scene: rttrace.s's (or rtocc.s's) x[rd], the
    state block rtsave would write afterwards, and the walk's tally (nodes, pops, triangle exits,
    max_depth) per ray."""
    rays = _rows(rays, RAY_WORDS, "rays")
    nodes, triangles = _rows(nodes, NODE_WORDS, "nodes"), _rows(triangles, TRIANGLE_WORDS, "triangles")
    rd = np.zeros(len(rays), np.uint32)
    record = np.zeros((len(rays), STATE_WORDS), np.uint32)
    tally = np.zeros(len(rays), _tally_dtype())
    _lib().xrtitrace_batch(len(rays), rays.ctypes.data, nodes.ctypes.data, triangles.ctypes.data, int(any_hit),
                           rd.ctypes.data, record.ctypes.data, tally.ctypes.data)
    return rd, record, tally
