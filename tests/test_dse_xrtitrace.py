"""The trace unit's steps (xrti/dse/xrtitrace.py): hand-checkable schedules on the memory ports,
spec/cycles.csv's rtitrace_step rows equal to the scheduler's, and the steps' dataflows executed with
the fp32 model equal to the numeric core where they compute."""
from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from xrti import cli
from xrti.dse import dataflow, schedule, xrti2, xrtitrace
from xrti.dse import sweep as dse
from xrti.numerics import xrti2_core

pytestmark = pytest.mark.needs("host")

CATALOGUE = schedule.load()
MANY = {"FMA": (16, 1, True), "CMP": (16, 1, True)}  # arithmetic never waits: only the ports do


def _table(ports: int, **counts) -> dict[str, int]:
    units = xrtitrace.config(CATALOGUE, {"MEM": (ports, 1, True), **counts})
    return xrtitrace.step_table(units, CATALOGUE)


@pytest.mark.parametrize("ports", [1, 2, 4])
def test_a_node_step_is_its_box_words_then_one_slab_chain(ports):
    """With arithmetic to spare: the last box word arrives after ceil(12 / ports) cycles, then the
    plane distance (sub 1, mul 1), the slab's last min/max (1), the box verdict (1) and the near-first
    compare (1) decide the next request. The 4 ref/count words load meanwhile, but never less than
    16 / ports cycles go by."""
    node = _table(ports, **MANY)["node"]
    assert node == math.ceil(12 / ports) + 5
    assert node >= 16 / ports


def test_one_port_a_node_takes_its_16_words_four_ports_a_quarter():
    one, four = _table(1)["node"], _table(4)["node"]
    assert one >= 16 and four >= 4 and one > four


def test_four_fmas_hold_back_four_ports():
    """24 subtractions and products per node on 4 FMAs: 6 cycles of issue, more than 3 of loads."""
    assert _table(4)["node"] > _table(4, **MANY)["node"]


def test_pop_start_end_and_the_triangle_steps():
    table = _table(1)
    fsm = CATALOGUE.fsm
    assert table["pop"] == 1  # a register-file read (no cycle) and one compare with t_max
    assert table["start"] == fsm.accept + fsm.issue and table["end"] == fsm.verdict + fsm.output
    # a triangle reads 9 words: at least 9 cycles on one port before it can decide anything but NO_RAY
    assert min(v for k, v in table.items() if ":" in k and not k.endswith("NO_RAY")) >= 9
    # rttri.s on its own pays the FSM's accept, issue, verdict and output around the same schedule
    rtibvh = {r[2]: int(r[3]) for r in xrti2.rows(xrtitrace.config(CATALOGUE), "free", CATALOGUE, "d")}
    head_tail = fsm.accept + fsm.issue + fsm.verdict + fsm.output
    assert all(table[k] == rtibvh[k] - head_tail for k in rtibvh if ":" in k)


def test_more_ports_never_slow_a_step():
    tables = [_table(p) for p in (1, 2, 4)]
    assert all(a[k] >= b[k] for a, b in zip(tables, tables[1:]) for k in a)


def test_node_step_dataflow_matches_the_core_and_chooses_the_next_step():
    """The node step's box tests are rtnode.s's (bit for bit against core/xrti2_box.c); the next step
    is the near child (a node or a leaf), the farther one pushed with its entry distance."""
    rng = np.random.default_rng(11)
    n = 300
    rays = np.zeros((n, 7), np.uint32)
    rays[:, 0:3] = np.asarray(rng.uniform(-2, 2, (n, 3)), np.float32).view(np.uint32)
    rays[:, 3:6] = np.asarray(rng.normal(size=(n, 3)), np.float32).view(np.uint32)
    rays[:, 6] = np.asarray(rng.uniform(0.5, 10, n), np.float32).view(np.uint32)
    o, d = rays[:, 0:3].view(np.float32), rays[:, 3:6].view(np.float32)
    nodes = np.zeros((n, 16), np.uint32)
    for k in range(2):
        centre = o + d * rng.uniform(0, 3, (n, 1))
        half = rng.uniform(0, 1, (n, 3))
        nodes[:, 6 * k:6 * k + 3] = np.asarray(centre - half, np.float32).view(np.uint32)
        nodes[:, 6 * k + 3:6 * k + 6] = np.asarray(centre + half, np.float32).view(np.uint32)
    nodes[:, 12:14] = rng.integers(0, 1000, (n, 2))
    nodes[:, 14:16] = rng.integers(0, 3, (n, 2))
    rd, record = xrti2_core.node_batch(rays, nodes)
    graph = xrtitrace.node_step()
    kinds = set()
    for i in range(n):
        _, values = dataflow.run(graph, xrti2.test_inputs(xrti2.load_ray(rays[i]), "node", nodes[i]),
                                           xrtitrace.OPERATIONS)
        assert values["rd"] == rd[i], i
        hits, near = rd[i] & 3, int(bool(rd[i] & 4) or (bool(rd[i] & 2) and not rd[i] & 1))
        ref, count = int(nodes[i][12 + near]), int(nodes[i][14 + near])
        expected = ("pop",) if not hits else ("leaf", ref, count) if count else ("node", ref)
        assert values[xrtitrace.NEXT] == expected, i
        pushed = values[xrtitrace.PUSH]
        if hits == 3:
            assert pushed == (int(nodes[i][13 - near]), int(nodes[i][15 - near]), record[i][11]), i
        else:
            assert pushed is None, i
        kinds.add((values[xrtitrace.NEXT][0], pushed is not None))
    assert kinds >= {("pop", False), ("node", False), ("leaf", False), ("node", True), ("leaf", True)}
