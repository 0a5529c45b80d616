"""`rti dse`: design-space exploration of the RTI.S datapath: cycles, area, energy and error per design.

A design is a variant's dataflow (xrti/dse/dataflow.py), a unit configuration (counts and speed grades
from spec/units.toml) and a scheduling discipline (xrti/dse/schedule.py: the RTL's states, an FSM of
one wave per state, or free list scheduling). For every design of the sweep: EX cycles per exit
path, cycles per test on a workload's exit-path mix (each case: its exit's figure less the
special-division saving per all-special wave, as the Spike plugin counts), the area proxy and its
um2, the energy per test (xrti/energy: the dataflow's operations on each case's exit path, plus the
leakage of the core and the units over the test's EX cycles), and the
variant's false-miss / false-hit rates and mesh cracks from the accuracy suite (xrti/numerics/accuracy.py;
the schedule never changes a result bit, so error is a property of the variant).

Writes designs.csv, dse.md and pareto.png to --out. `--emit-cycles FILE --design ID` instead writes
a spec/cycles.csv-format table with that design's rti_exit rows, for the plugin's $RTI_CYCLES (for an
Xrti 2 design, rtibvh:... or rtitrace:..., its rtibvh rows and the trace unit's rtitrace_step rows).
`--family xrti2 --frames SCENE` sweeps Xrti 2's unit instead: ports, unit counts and divider grades,
each design's frame on the in-Spike RI5CY model (xrti/dse/xrti2_sweep.py).
"""
from __future__ import annotations

import argparse
import csv
import itertools
import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from xrti.numerics import core
from xrti.dse import dataflow, xrti2, xrtitrace
from xrti.dse import frames, xrti2_sweep
from xrti.energy import model as energy_model
from xrti.dse import schedule
from xrti.parallel import jobs as parallel
from xrti.paths import BUILD, CYCLES
from xrti.render.mesh import MeshError

WORKLOADS = ("hardcases", "aimed")  # or a CSV of variant,exit,special_div_waves,count
ACCURACY_CSV = BUILD / "accuracy" / "accuracy.csv"


# ---- designs ----

@dataclass(frozen=True)
class Design:
    variant: str
    discipline: str
    config: tuple  # schedule.Unit, one per class

    @property
    def id(self) -> str:
        units = ":".join(u.label for u in self.config if u.kind in xrti2.KINDS)
        return f"{self.variant}:{self.discipline}:{units}"


def parse_design(text: str, catalogue: schedule.Catalogue) -> Design:
    """The inverse of Design.id, e.g. 'rtiwt:free:FMA4x1p:DIV3x7i:CMP1x1p'."""
    try:
        variant, discipline, *units = text.split(":")
        counts = {}
        for label in units:
            kind = next(k for k in xrti2.KINDS if label.startswith(k))
            count, grade = label[len(kind):].split("x")
            counts[kind] = (int(count), int(grade[:-1]), grade[-1] == "p")
        if variant in (xrti2.VARIANT, xrtitrace.VARIANT):
            config = xrti2.config(catalogue, counts)
        else:
            config = catalogue.config({k: (n, catalogue.grade(k, *g)) for k, (n, *g) in counts.items()})
    except (ValueError, StopIteration, KeyError) as error:
        raise ValueError(f"cannot read design {text!r} (expected e.g. rtiwt:free:FMA4x1p:DIV3x7i:CMP1x1p or "
                         f"{xrti2.VARIANT}:free:FMA4x1p:DIV3x12i:CMP4x1p:MEM1x1p): {error}")
    if variant == xrtitrace.VARIANT and discipline != "free":
        raise ValueError(f"design {text!r}: the trace unit's steps are free-scheduled only")
    if variant not in (*core.VARIANTS, xrti2.VARIANT, xrtitrace.VARIANT) or discipline not in schedule.DISCIPLINES:
        raise ValueError(f"design {text!r}: unknown variant or discipline")
    return Design(variant, discipline, config)


def rtl_design(variant: str, catalogue: schedule.Catalogue) -> Design:
    return Design(variant, "rtl", catalogue.rtl_config())


def sweep_designs(catalogue: schedule.Catalogue, variants, disciplines, counts: dict[str, list[int]]) -> list[Design]:
    """Every variant x discipline x unit count x speed grade; plus the RTL itself (rti always: the
    reference for the budget and the hit latency)."""
    choices = [[(kind, (n, grade)) for n in counts[kind] for grade in catalogue.grades[kind]]
               for kind in schedule.ARITHMETIC]
    configs = [catalogue.config(dict(combo)) for combo in itertools.product(*choices)]
    designs = [rtl_design(v, catalogue) for v in catalogue.rtl_variants if v in variants or v == "rti"]
    designs += [Design(v, d, c) for v in variants for d in disciplines for c in configs]
    return designs


# ---- workloads: exit-path mixes ----

def aimed_cases(n: int, seed: int) -> np.ndarray:
    """Random triangles in [-1, 1]^3, each with a ray from 3 units away aimed at the point of
    barycentrics (b1, b2) uniform in [-0.25, 1.25]^2: about a third hit."""
    rng = np.random.default_rng(seed)
    p = rng.uniform(-1, 1, (n, 3, 3))
    b = rng.uniform(-0.25, 1.25, (n, 2, 1))
    target = p[:, 0] + b[:, 0] * (p[:, 1] - p[:, 0]) + b[:, 1] * (p[:, 2] - p[:, 0])
    direction = rng.normal(size=(n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    blocks = np.concatenate([p.reshape(n, 9), target - 3 * direction, direction], axis=1)
    return blocks.astype(np.float32).view(np.uint32)


def workload_words(name: str, cases: int, seed: int) -> np.ndarray:
    if name == "hardcases":
        from xrti.numerics import hardcases

        return hardcases.build_suite("small", seed).words
    return aimed_cases(cases, seed)


def measured_mix(words: np.ndarray, variants) -> dict[str, Counter]:
    """{variant: Counter((exit, special_div_waves) -> cases)} from the numeric core."""
    mixes = {}
    for variant in variants:
        out = core.intersect_batch(variant, words)
        names = core.exit_names(variant)
        mixes[variant] = Counter((names[e], int(w)) for e, w in zip(out["exit"], out["special_div_waves"]))
    return mixes


def read_mix(path: Path) -> dict[str, Counter]:
    """A measured mix (e.g. a rendered frame's): CSV rows variant,exit,special_div_waves,count."""
    mixes: dict[str, Counter] = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            mixes.setdefault(row["variant"], Counter())[(row["exit"], int(row["special_div_waves"]))] += int(row["count"])
    return mixes


def cycles_per_test(mix: Counter, timing: schedule.Timing) -> float:
    total = sum(mix.values())
    return sum(n * (timing.exits[e] - timing.saving * w) for (e, w), n in mix.items()) / total


def dynamic_pj_per_test(mix: Counter, exit_pj: dict[str, float]) -> float:
    """Mean energy of the dataflow's operations over the mix (the schedule changes when, not what)."""
    return sum(n * exit_pj[e] for (e, _), n in mix.items()) / sum(mix.values())


# ---- error, from the accuracy suite ----

def _accuracy_rows(path: Path) -> list[dict]:
    if path.exists():
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    from xrti.numerics.accuracy import evaluate

    return evaluate(source="host")["rows"]


def error_by_variant(path: Path = ACCURACY_CSV) -> dict[str, dict]:
    """{variant: FM %, FH % over the hard categories' non-boundary cases, cracks on the meshes}."""
    from xrti.numerics.accuracy import HARD_CATEGORIES
    from xrti.numerics.hardcases import MESH_CATEGORIES

    totals: dict[str, Counter] = {}
    for row in _accuracy_rows(path):
        if row["param"] != "all":
            continue
        t = totals.setdefault(row["variant"], Counter())
        if row["category"] in HARD_CATEGORIES:
            for key in ("false_miss", "false_hit", "n_ref_hit", "n_ref_miss"):
                t[key] += int(float(row[key]))
        if row["category"] in MESH_CATEGORIES:
            t["cracks"] += int(float(row["cracks"] or 0))
    return {v: {"fm_pct": 100 * t["false_miss"] / t["n_ref_hit"], "fh_pct": 100 * t["false_hit"] / t["n_ref_miss"],
                "cracks": t["cracks"]} for v, t in totals.items()}


# ---- evaluation ----

@dataclass(frozen=True)
class Point:
    design: Design
    timing: schedule.Timing
    area: float  # the proxy, FMA = 1
    cycles: float  # per test, on the workload
    error: dict
    area_um2: float = np.nan
    energy_pj: float = np.nan  # per test, on the workload: dynamic + leakage of the core and the units

    @property
    def hit(self) -> int:
        return self.timing.hit


def evaluate(designs, mixes: dict[str, Counter], errors: dict[str, dict], catalogue,
             energy: energy_model.Model | None = None) -> list[Point]:
    energy = energy or energy_model.load()
    graphs = {v: dataflow.describe(v) for v in {d.variant for d in designs}}
    dynamic = {v: dynamic_pj_per_test(mixes[v], energy.exit_energy(g)) for v, g in graphs.items()}
    points = []
    for design in tqdm(designs, desc="designs", disable=None, mininterval=1):
        t = schedule.timing(graphs[design.variant], design.config, design.discipline, catalogue)
        area, cycles = schedule.area(design.config), cycles_per_test(mixes[design.variant], t)
        um2 = area * energy.fma_um2
        pj = dynamic[design.variant] + energy.static_pj(energy.core_um2 + um2, cycles)
        points.append(Point(design, t, area, cycles, errors.get(design.variant, {}), um2, pj))
    return points


def _wrong_pct(p: Point) -> float:
    return p.error.get("fm_pct", np.nan) + p.error.get("fh_pct", np.nan)


def pareto(points: list[Point]) -> list[Point]:
    """Designs no other design beats on area, cycles per test, energy per test and error at once."""
    values = np.array([(p.area, p.cycles, p.energy_pj, _wrong_pct(p)) for p in points])
    front = []
    for i, v in enumerate(values):
        no_worse = np.all(values <= v, axis=1)
        better = np.any(values < v, axis=1)
        if not np.any(no_worse & better):
            front.append(points[i])
    return sorted(front, key=lambda p: (p.area, p.cycles))


def within_budget(p: Point, budget: Point) -> bool:
    """At or under the paper's unit budget: no more units of any class, and no more area."""
    counts = {u.kind: u.count for u in budget.design.config if u.kind in schedule.ARITHMETIC}
    return p.area <= budget.area + 1e-9 and all(u.count <= counts[u.kind] for u in p.design.config
                                                if u.kind in schedule.ARITHMETIC)


def uses_rtl_grades(p: Point, catalogue) -> bool:
    """Only the unit grades the RTL is built from (FMA 2 cycles, DIV 14 iterative): no assumed speed-up."""
    return all(u.grade == rtl.grade for u, rtl in zip(p.design.config, catalogue.rtl_config()))


def findings(points: list[Point], catalogue) -> dict:
    """The issue's questions: best at the paper's budget, cheapest at the RTL's hit latency, the
    watertight 35-cycle goal."""
    rtl = next(p for p in points if p.design == rtl_design("rti", catalogue))
    in_budget = [p for p in points if within_budget(p, rtl)]
    fastest = lambda ps: min(ps, key=lambda p: (p.cycles, p.area), default=None)
    cheapest = lambda ps: min(ps, key=lambda p: (p.area, p.cycles), default=None)
    variants = sorted({p.design.variant for p in points}, key=core.VARIANTS.index)
    wt = [p for p in in_budget if p.design.variant == "rtiwt"]
    return {
        "rtl": rtl,
        "best_in_budget": {v: fastest([p for p in in_budget if p.design.variant == v]) for v in variants},
        "cheapest_rtl_hit": {v: cheapest([p for p in points if p.design.variant == v and p.hit <= rtl.hit])
                             for v in variants},
        "least_energy_in_budget": {v: min([p for p in in_budget if p.design.variant == v],
                                          key=lambda p: (p.energy_pj, p.area), default=None) for v in variants},
        "wt_fastest_hit": min(wt, key=lambda p: (p.hit, p.area), default=None),
        "wt_goal": cheapest([p for p in wt if p.hit <= 35 and p.error.get("cracks", 1) == 0]),
    }


def critical_paths(catalogue, variants) -> list[tuple[str, str, str, int]]:
    """(variant, FMA grade, DIV grade, EX-cycle floor = critical path + fixed FSM cycles)."""
    fsm = catalogue.fsm
    fixed = fsm.accept + fsm.issue + fsm.verdict + fsm.output
    rows = []
    for v in variants:
        g = dataflow.describe(v)
        for fma, div in itertools.product(catalogue.grades["FMA"], catalogue.grades["DIV"]):
            config = catalogue.config({"FMA": (1, fma), "DIV": (1, div), "CMP": (1, catalogue.grades["CMP"][0])})
            rows.append((v, fma.tag, div.tag, schedule.critical_path(g, config) + fixed))
    return rows


# ---- output ----

def _exits_text(t: schedule.Timing) -> str:
    return " ".join(f"{e}={c}" for e, c in t.exits.items())


CSV_COLUMNS = ("design", "variant", "discipline", "units", "area_proxy", "area_um2", "energy_pj_per_test", "states",
               "cycles_per_test", "hit_cycles",
               "special_div_wave_saving", "false_miss_pct", "false_hit_pct", "cracks", "pareto", "exit_cycles")


def write_csv(path: Path, points: list[Point], front: set) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(CSV_COLUMNS)
        for p in points:
            w.writerow([p.design.id, p.design.variant, p.design.discipline, schedule.config_label(p.design.config),
                        f"{p.area:.3f}", f"{p.area_um2:.0f}", f"{p.energy_pj:.1f}", p.timing.states or "", f"{p.cycles:.2f}", p.hit, p.timing.saving,
                        _fmt(p.error.get("fm_pct")), _fmt(p.error.get("fh_pct")), p.error.get("cracks", ""),
                        int(p.design.id in front), _exits_text(p.timing)])


def _fmt(value, digits: int = 3) -> str:
    return "–" if value is None or (isinstance(value, float) and np.isnan(value)) else f"{value:.{digits}g}"


def _row(p: Point) -> str:
    return (f"| `{p.design.id}` | {p.area:.2f} | {p.area_um2:,.0f} | {p.cycles:.1f} | {p.energy_pj:,.0f} | {p.hit} "
            f"| {_fmt(p.error.get('fm_pct'))} "
            f"| {_fmt(p.error.get('fh_pct'))} | {p.error.get('cracks', '–')} |")


TABLE_HEAD = ["| design | area proxy | µm² | cycles/test | pJ/test | hit EX | FM % | FH % | cracks |",
              "|---|---|---|---|---|---|---|---|---|"]


def _findings_lines(found: dict, scope: str) -> list[str]:
    rtl = found["rtl"]
    lines = [f"## Best design at the paper's unit budget, {scope}", "",
             f"At most 6 FMA, 3 DIV, 1 CMP and at most the RTL's area proxy {rtl.area:.2f}; fastest on the workload.",
             "", *TABLE_HEAD, *[_row(p) for p in found["best_in_budget"].values() if p], "",
             f"## Cheapest design matching the RTL's hit latency ({rtl.hit} EX cycles), {scope}", "", *TABLE_HEAD,
             *[_row(p) for p in found["cheapest_rtl_hit"].values() if p], "",
             f"## Least energy per test at the paper's unit budget, {scope}", "", *TABLE_HEAD,
             *[_row(p) for p in found["least_energy_in_budget"].values() if p], "",
             f"## Goal: rtiwt hit <= 35 EX cycles with 0 cracks at or under the paper's budget, {scope}", ""]
    fastest, goal = found["wt_fastest_hit"], found["wt_goal"]
    lines.append(f"MET: cheapest such design `{goal.design.id}`, hit {goal.hit}, area {goal.area:.2f}." if goal
                 else "NOT MET by any swept design.")
    if fastest:
        lines.append(f"Fastest rtiwt hit within the budget: `{fastest.design.id}`, {fastest.hit} EX cycles.")
    return lines + [""]


def _floor_lines(floors) -> list[str]:
    divs = list(dict.fromkeys(d for _, _, d, _ in floors))
    lines = ["## EX-cycle floors: critical path + accept, issue, verdict, output, with unlimited units", "",
             "| variant | FMA grade | " + " | ".join(f"DIV {d}" for d in divs) + " |", "|---|---|" + "---|" * len(divs)]
    for (v, f), group in itertools.groupby(floors, key=lambda r: r[:2]):
        lines.append(f"| {v} | {f} | " + " | ".join(str(c) for *_, c in group) + " |")
    return lines + ["", "rtiwt's hit path holds two dependent divisions (the shear's 1/dz, then 1/det) and 8 "
                        "dependent FMA-class operations; rti's holds t = num/den and e1 = a1/d1 in series, and its "
                        "7 divisions share the dividers; rtimt's holds its one division.", ""]


def markdown(points, front, found_all, found_rtl_grades, floors, run_info: dict) -> str:
    rtl = found_all["rtl"]
    lines = ["# RTI.S design-space exploration", "", ", ".join(f"{k}: {v}" for k, v in run_info.items()) + ".", "",
             f"{len(points)} designs. Cycles/test: mean EX cycles on the workload's exit-path mix. Area: a PROXY, "
             "unit counts x relative unit areas (1.0 = one fp32 FMA), every figure an assumption with its reason in "
             "spec/units.toml; SIMPLE logic, registers and the FSM are not counted, nor whether a faster grade "
             f"closes timing. µm²: the proxy x one FMA slice ({energy_model.load().fma_um2:,.0f} µm² at 45 nm, "
             "spec/energy.toml). pJ/test: the dataflow's operations on each case's exit path (a schedule changes "
             "when they run, not which), plus the leakage of the core and the units over the test's EX cycles "
             "(xrti/energy/README.md). FM/FH: false-miss / false-hit % on the accuracy suite's hard categories (H2-H13, "
             "non-boundary); cracks: its mesh tests H3+H4. Design ids: variant:discipline:units, a unit as "
             "KINDcount x latency, p = pipelined, i = iterative.", "",
             "## Reference: the RTL", "", *TABLE_HEAD, _row(rtl), "",
             f"Exit paths: {_exits_text(rtl.timing)}; saving per special division wave {rtl.timing.saving}.", "",
             "## Pareto front (area, cycles/test, pJ/test, FM+FH)", "", *TABLE_HEAD, *[_row(p) for p in front], ""]
    lines += _findings_lines(found_rtl_grades, "with the RTL's unit grades (FMA 2p, DIV 14i, CMP 1p)")
    lines += _findings_lines(found_all, "with any grade of spec/units.toml (1-cycle FMA, 12- and 7-cycle DIV included)")
    lines += _floor_lines(floors)
    lines += ["Full list: designs.csv."]
    return "\n".join(lines) + "\n"


def plot(path: Path, points: list[Point], front: list[Point], rtl: Point) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    axes_of = {"area_um2": "area, µm² (45 nm, spec/energy.toml)", "cycles": "EX cycles per test (workload mix)",
               "energy_pj": "pJ per test (workload mix)"}
    pairs = [("area_um2", "cycles"), ("energy_pj", "cycles"), ("area_um2", "energy_pj")]
    fig, axes = plt.subplots(1, 3, figsize=(17, 5))
    for ax, (x, y) in zip(axes, pairs):
        for variant in core.VARIANTS:
            mine = [p for p in points if p.design.variant == variant]
            if mine:
                ax.scatter([getattr(p, x) for p in mine], [getattr(p, y) for p in mine], s=8, alpha=0.35, label=variant)
        ax.plot([getattr(p, x) for p in front], [getattr(p, y) for p in front], "k.", ms=7,
                label="Pareto (area, cycles, energy, error)")
        pair_front = _front_2d(points, x, y)
        ax.step([getattr(p, x) for p in pair_front], [getattr(p, y) for p in pair_front], "k-", where="post", lw=0.8,
                label="front in these two")
        ax.scatter([getattr(rtl, x)], [getattr(rtl, y)], marker="*", s=200, c="red", label="the RTL")
        ax.set_xlabel(axes_of[x])
        ax.set_ylabel(axes_of[y])
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("RTI.S designs: cycles, area and energy per test")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _front_2d(points: list[Point], x: str, y: str) -> list[Point]:
    """The designs no other beats on both x and y, in increasing x."""
    front, best = [], np.inf
    for p in sorted(points, key=lambda p: (getattr(p, x), getattr(p, y))):
        if getattr(p, y) < best:
            front.append(p)
            best = getattr(p, y)
    return front


# ---- closing the loop: a design's cycle table for the plugin ----

DATAFLOW_TABLES = ("rtibvh_exit", xrtitrace.TABLE)  # every row of these tables comes from a dataflow


def _replace_rows(path: Path, base: Path, mine: dict, variants) -> None:
    """Write base with the rows of `variants` keyed (table, key) in `mine` replaced; every row of those
    variants in DATAFLOW_TABLES must be one of mine, and each of mine must be in base."""
    with open(base, newline="") as f:
        rows = list(csv.reader(f))
    listed = {(r[0], r[2]) for r in rows[1:] if r[1] in variants and (r[0] in DATAFLOW_TABLES or (r[0], r[2]) in mine)}
    if listed != set(mine):
        raise ValueError(f"{base} lists {sorted(listed)} for {', '.join(variants)}, the dataflows {sorted(mine)}")
    rows = [mine.get((r[0], r[2]), r) if r[1] in variants else r for r in rows]
    with open(path, "w", newline="") as f:
        csv.writer(f, lineterminator="\n").writerows(rows)


def emit_xrti2_cycles(path: Path, design: Design, catalogue, base: Path = CYCLES) -> list[list[str]]:
    """spec/cycles.csv with Xrti 2's rtray.s, rtnode.s, rttri.s and rtany.s rows replaced by the design's;
    for a trace design (rtitrace) also its rtitrace_step rows: the walk runs on the same unit."""
    units, label = design.config, design.id
    rtibvh_label = f"{xrti2.VARIANT}:{label.split(':', 1)[1]}"
    mine = xrti2.rows(units, design.discipline, catalogue, rtibvh_label)
    if design.variant == xrtitrace.VARIANT:
        mine += xrtitrace.rows(units, catalogue, label)
    _replace_rows(path, base, {(r[0], r[2]): r for r in mine}, {r[1] for r in mine})
    return mine


def emit_cycles(path: Path, design: Design, catalogue, base: Path = CYCLES) -> schedule.Timing:
    """spec/cycles.csv with the design's variant's rti_exit and saving rows replaced."""
    t = schedule.timing(dataflow.describe(design.variant), design.config, design.discipline, catalogue)
    with open(base, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    listed = {r[2] for r in body if r[0] == "rti_exit" and r[1] == design.variant}
    if listed != set(t.exits):
        raise ValueError(f"{base} lists exits {sorted(listed)} for {design.variant}, the dataflow {sorted(t.exits)}")
    source = (f"rti dse design {design.id}: {design.discipline} schedule of xrti/dse/dataflow.py on spec/units.toml, "
              f"area proxy {schedule.area(design.config):.2f}")
    for r in body:
        if r[1] == design.variant and r[0] == "rti_exit":
            r[3], r[4] = str(t.exits[r[2]]), source
        elif r[1] == design.variant and r[0] == "rti_rule" and r[2] == "special_div_wave_saving":
            r[3], r[4] = str(t.saving), source
    with open(path, "w", newline="") as f:
        csv.writer(f, lineterminator="\n").writerows([header] + body)
    return t


# ---- the command ----

def _counts(text: str) -> list[int]:
    return [int(x) for x in text.split(",")]


def parse_args(argv, catalogue):
    sweep = catalogue.sweep
    parser = argparse.ArgumentParser(prog="rti dse", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--variants", nargs="+", choices=core.VARIANTS, default=list(core.VARIANTS))
    parser.add_argument("--disciplines", nargs="+", choices=schedule.DISCIPLINES[1:], default=sweep["disciplines"])
    parser.add_argument("--family", choices=("xrti1", "xrti2"), default="xrti1",
                        help="xrti1: RTI.S's datapath on test workloads (default); xrti2: Xrti 2's unit (rtibvh, "
                             "rtitrace) over ports and unit counts, each design on a frame of --frames SCENE "
                             "(xrti/dse/xrti2_sweep.py)")
    for kind in (*schedule.ARITHMETIC, "MEM"):
        defaults = f"{sweep.get(f'{kind}_count', '–')} (xrti1), {sweep['xrti2'][kind]} (xrti2)"
        parser.add_argument(f"--{kind.lower()}-counts", type=_counts, default=None,
                            help=f"comma-separated {kind} unit counts to sweep (default {defaults})")
    parser.add_argument("--workload", default="hardcases",
                        help="exit-path mix: hardcases (the accuracy suite, small), aimed (random rays aimed near "
                             "random triangles), or a CSV of variant,exit,special_div_waves,count")
    parser.add_argument("--cases", type=int, default=20000, help="cases of the 'aimed' workload")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--accuracy", type=Path, default=ACCURACY_CSV,
                        help="accuracy.csv of `rti accuracy`; computed on the host if absent")
    parser.add_argument("--out", type=Path, default=BUILD / "dse", help="directory for designs.csv, dse.md, pareto.png")
    parser.add_argument("--emit-cycles", type=Path, metavar="FILE",
                        help="write a cycles.csv-format table for --design (no sweep), for RTI_CYCLES")
    parser.add_argument("--design", help="a design id from designs.csv, e.g. rtiwt:free:FMA4x1p:DIV3x7i:CMP1x1p")
    parser.add_argument("--frames", metavar="SCENE",
                        help="also render SCENE in Spike under the front's designs (xrti/dse/frames.py): frames.md/csv")
    parser.add_argument("--frame-size", type=int, default=32, help="image width and height of --frames")
    parser.add_argument("--div-latencies", type=_counts, default=None,
                        help=f"--family xrti2: iterative divider grades to sweep, by latency "
                             f"(default {sweep['xrti2']['DIV_latency']}; spec/units.toml [units.DIV])")
    parser.add_argument("--xrti2-variants", nargs="+", choices=xrti2_sweep.VARIANTS, default=list(xrti2_sweep.VARIANTS),
                        help="--family xrti2: the designs of the unit to sweep")
    parser.add_argument("--frame-designs", type=int, default=6,
                        help="how many front designs --frames renders (those with the fewest cycles per test)")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    parallel.add_arguments(parser)
    args = parser.parse_args(argv)
    for kind in (*schedule.ARITHMETIC, "MEM"):
        name = f"{kind.lower()}_counts"
        if getattr(args, name) is None:
            setattr(args, name, sweep["xrti2"][kind] if args.family == "xrti2" else sweep.get(f"{kind}_count"))
    return args


def xrti2_main(args, catalogue) -> int:
    """--family xrti2: every design's frame of --frames on the detailed model."""
    if not args.frames:
        print("rti dse: --family xrti2 needs --frames SCENE", file=sys.stderr)
        return 2
    counts = {kind: getattr(args, f"{kind.lower()}_counts") for kind in xrti2.KINDS}
    points = xrti2_sweep.designs(catalogue, args.xrti2_variants, counts,
                                 args.div_latencies or catalogue.sweep["xrti2"]["DIV_latency"])
    try:
        software, rows = xrti2_sweep.measure(args.frames, args.frame_size, points, catalogue, args.jobs,
                                             args.scheduler, args.quiet)
    except (MeshError, parallel.JobError, RuntimeError) as error:
        print(f"rti dse: {error}", file=sys.stderr)
        return 2
    print(xrti2_sweep.write(args.out, software, rows))
    print(f"wrote {args.out}/xrti2_designs.csv, xrti2.md, xrti2_pareto.png")
    return 0


def main(argv=None) -> int:
    catalogue = schedule.load()
    args = parse_args(argv, catalogue)
    if args.emit_cycles or args.design:
        if not (args.emit_cycles and args.design):
            print("rti dse: --emit-cycles and --design go together", file=sys.stderr)
            return 2
        design = parse_design(args.design, catalogue)
        if design.variant in (xrti2.VARIANT, xrtitrace.VARIANT):
            rows = emit_xrti2_cycles(args.emit_cycles, design, catalogue)
            print(f"wrote {args.emit_cycles}: {design.id}: " + ", ".join(f"{r[2]} {r[3]}" for r in rows))
            return 0
        t = emit_cycles(args.emit_cycles, design, catalogue)
        print(f"wrote {args.emit_cycles}: {design.id}: {_exits_text(t)}; special_div_wave_saving {t.saving}")
        return 0
    if args.family == "xrti2":
        return xrti2_main(args, catalogue)

    if args.workload in WORKLOADS:
        mixes = measured_mix(workload_words(args.workload, args.cases, args.seed), set(args.variants) | {"rti"})
    else:
        mixes = read_mix(Path(args.workload))
        if "rti" not in mixes:
            print(f"rti dse: {args.workload} needs rti rows (the RTL reference)", file=sys.stderr)
            return 2
        args.variants = [v for v in args.variants if v in mixes]  # a measured mix covers what it ran
    counts = {kind: getattr(args, f"{kind.lower()}_counts") for kind in schedule.ARITHMETIC}
    designs = sweep_designs(catalogue, args.variants, args.disciplines, counts)
    points = evaluate(designs, mixes, error_by_variant(args.accuracy), catalogue)
    front = pareto(points)
    found = findings(points, catalogue)
    found_rtl_grades = findings([p for p in points if uses_rtl_grades(p, catalogue)], catalogue)
    floors = critical_paths(catalogue, args.variants)
    run_info = {"workload": args.workload, "seed": args.seed,
                "accuracy": str(args.accuracy) if args.accuracy.exists() else "computed on the host (rti accuracy)"}
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv(args.out / "designs.csv", points, {p.design.id for p in front})
    text = markdown(points, front, found, found_rtl_grades, floors, run_info)
    (args.out / "dse.md").write_text(text)
    plot(args.out / "pareto.png", points, front, found["rtl"])
    print(text)
    print(f"wrote {args.out}/designs.csv, dse.md, pareto.png")
    if args.frames:
        chosen = sorted(front, key=lambda p: (p.cycles, p.area))[:args.frame_designs]
        try:
            rows = frames.sweep(chosen, args.frames, args.frame_size, lambda path, d: emit_cycles(path, d, catalogue),
                                args.jobs, args.scheduler, args.quiet)
        except (MeshError, parallel.JobError) as error:
            print(f"rti dse: {error}", file=sys.stderr)
            return 2
        text = frames.markdown(rows, args.frames, args.frame_size)
        (args.out / "frames.md").write_text(text)
        with open(args.out / "frames.csv", "w", newline="") as f:
            writer = csv.DictWriter(f, list(rows[0]), lineterminator="\n")
            writer.writeheader()
            writer.writerows(rows)
        print(text)
        print(f"wrote {args.out}/frames.md, frames.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
