"""`rti dse --family xrti2 --frames SCENE`: Xrti 2's unit over memory ports and unit counts, each design
on a real frame: area proxy against frame cycles.

Two designs of the unit: rtibvh (the node and triangle tests, the traversal loop on the core:
xrti/dse/xrti2.py) and rtitrace (the walk in the unit, rttrace.s / rtocc.s: xrti/dse/xrtitrace.py,
the same units plus a walker and its stack). Each design's cycle table (`rti dse --emit-cycles`) goes
to the Spike plugin through RTI_CYCLES, and the frame runs on the in-Spike detailed RI5CY model
(rv32imf, xrti/dse/frames.py run_timed_frame); designs whose tables are equal share one frame.
Speedups are against sw_best's frame of the same scene image in the same run.

Writes xrti2_designs.csv, xrti2.md and xrti2_pareto.png to --out.
"""
from __future__ import annotations

import csv
import itertools
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path

from xrti.dse import frames, schedule, xrti2, xrtitrace
from xrti.parallel import jobs as parallel

VARIANTS = (xrti2.VARIANT, xrtitrace.VARIANT)  # design variant = frame variant
KINDS = xrti2.KINDS  # FMA, DIV, CMP, MEM


@dataclass(frozen=True)
class Design:
    variant: str
    units: tuple

    @property
    def id(self) -> str:
        """sweep.Design's id of the free-scheduled design (sweep.parse_design reads it back)."""
        from xrti.dse import sweep  # sweep imports this module

        return sweep.Design(self.variant, "free", self.units).id

    @property
    def ports(self) -> int:
        return next(u.count for u in self.units if u.kind == "MEM")

    @property
    def area(self) -> float:
        return xrtitrace.area(self.units) if self.variant == xrtitrace.VARIANT else xrti2.area(self.units)


DESIGN_IN_SOURCE = re.compile(r"^rti dse design (\S+?): ")


def table_design(variant: str, table_file: Path | None = None) -> Design:
    """The design behind a cycle table's rows of `variant` (spec/cycles.csv, or $RTI_CYCLES): the id
    their source names (`rti dse --emit-cycles`). Every scheduled row must name the same one."""
    from xrti.dse import sweep
    from xrti.timing import table

    ids = {m.group(1) for r in table.rows(table_file) if r["variant"] == variant
           for m in [DESIGN_IN_SOURCE.match(r["source"])] if m}
    if len(ids) != 1:
        raise ValueError(f"{table_file or table.path()}: the {variant} rows name {len(ids)} designs "
                         f"({', '.join(sorted(ids)) or 'none'}), not one")
    design = sweep.parse_design(ids.pop(), schedule.load())
    return Design(design.variant, design.config)


def designs(catalogue: schedule.Catalogue, variants, counts: dict[str, list[int]],
            div_latencies=(xrti2.DEFAULT_COUNTS["DIV"][1],)) -> list[Design]:
    """Every variant x unit counts x divider grade (by latency; the other classes at Xrti 2's default
    grades: 1-cycle FMA and compare, as RI5CY's FPU, and 1-cycle 32-bit ports)."""
    out = []
    for *combo, div_latency in itertools.product(*(counts[k] for k in KINDS), div_latencies):
        grades = {k: xrti2.DEFAULT_COUNTS[k][1:] for k in KINDS} | {"DIV": (div_latency, False)}
        units = xrti2.config(catalogue, {k: (n, *grades[k]) for k, n in zip(KINDS, combo)})
        out += [Design(v, units) for v in variants]
    return out


def table_rows(design: Design, catalogue: schedule.Catalogue) -> list[list[str]]:
    """The design's own rows (rtibvh's, and rtitrace's steps for a trace design)."""
    rows = xrti2.rows(design.units, "free", catalogue, design.id)
    return rows + (xrtitrace.rows(design.units, catalogue, design.id) if design.variant == xrtitrace.VARIANT else [])


def table_text(design: Design, catalogue: schedule.Catalogue) -> str:
    """The full cycles.csv the plugin reads for this design (rti dse --emit-cycles)."""
    from xrti.dse import sweep

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "cycles.csv"
        sweep.emit_xrti2_cycles(path, sweep.parse_design(design.id, catalogue), catalogue)
        return path.read_text()


def measure(scene_name: str, size: int, points: list[Design], catalogue, workers: int = 1,
            scheduler: str | None = None, quiet: bool = False) -> tuple[dict, list[dict]]:
    """(sw_best's frame, one row per design): frame cycles on the detailed model, speedup, area."""
    from xrti.render.scene import build_scene

    image = build_scene(scene_name, size, size).to_bytes()
    figures = {d.id: tuple((r[0], r[2], r[3]) for r in table_rows(d, catalogue)) for d in points}
    unique: dict[tuple, Design] = {}
    for d in points:
        unique.setdefault((d.variant, figures[d.id]), d)
    jobs = [frames.FrameJob("sw_best", frames.SOFTWARE, image, None)]
    jobs += [frames.FrameJob(d.id, d.variant, image, table_text(d, catalogue)) for d in unique.values()]
    results = parallel.run(frames.run_timed_frame, jobs, workers=workers, scheduler=scheduler,
                           names=[j.name for j in jobs], label=f"{scene_name} frames", quiet=quiet)
    software = results[0]
    by_table = {key: r for key, r in zip(unique, results[1:])}
    rows = []
    for d in points:
        r = by_table[(d.variant, figures[d.id])]
        rows.append({"scene": scene_name, "size": size, "design": d.id, "variant": d.variant, "ports": d.ports,
                     "area_proxy": round(d.area, 3), "frame_cycles": r["frame_cycles"],
                     "accelerator_cycles": sum(h.get("cycles", {}).get("total", 0) for h in r["stats"].values()),
                     "speedup_over_sw_best": software["frame_cycles"] / r["frame_cycles"]})
    return software, rows


def pareto(rows: list[dict]) -> list[dict]:
    """The designs no other beats on both area and frame cycles, by increasing area."""
    front, best = [], float("inf")
    for r in sorted(rows, key=lambda r: (r["area_proxy"], r["frame_cycles"])):
        if r["frame_cycles"] < best:
            front.append(r)
            best = r["frame_cycles"]
    return front


def markdown(software: dict, rows: list[dict], front: list[dict]) -> str:
    scene, size = rows[0]["scene"], rows[0]["size"]
    head = ["| design | area proxy | ports | frame cycles | speedup vs sw_best |", "|---|---|---|---|---|"]
    line = lambda r: (f"| `{r['design']}` | {r['area_proxy']:.2f} | {r['ports']} | {r['frame_cycles']:,} | "
                      f"{r['speedup_over_sw_best']:.2f}× |")
    best = {(r["variant"], r["ports"]): min((x for x in rows if (x["variant"], x["ports"]) == (r["variant"], r["ports"])),
                                            key=lambda x: (x["frame_cycles"], x["area_proxy"])) for r in rows}
    lines = [f"# Xrti 2's unit: {scene} {size}×{size}, {frames.DETAILED_MODEL}", "",
             f"sw_best: {software['frame_cycles']:,} cycles. {len(rows)} designs. Area: a proxy (1.0 = one fp32 "
             "FMA slice, spec/units.toml), the memory ports and (rtitrace) the stack included. Design ids: "
             "variant:free:units, a unit KINDcount x latency (p pipelined, i iterative).", "",
             "## Pareto front (area, frame cycles)", "", *head, *map(line, front), "",
             "## Fastest design per variant and port count", "", *head, *map(line, sorted(best.values(), key=lambda r: (
                 r["variant"], r["ports"]))), ""]
    return "\n".join(lines) + "\n"


def plot(path: Path, rows: list[dict], front: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5))
    markers = {1: "o", 2: "s", 4: "^"}
    for variant in VARIANTS:
        for ports in sorted({r["ports"] for r in rows}):
            mine = [r for r in rows if r["variant"] == variant and r["ports"] == ports]
            if mine:
                ax.scatter([r["area_proxy"] for r in mine], [r["speedup_over_sw_best"] for r in mine], s=18, alpha=0.6,
                           marker=markers.get(ports, "x"), label=f"{variant}, {ports} port{'s' * (ports > 1)}")
    ax.step([r["area_proxy"] for r in front], [r["speedup_over_sw_best"] for r in front], "k-", where="post", lw=0.8,
            label="Pareto front")
    ax.set_xlabel("area proxy (FMA slices, spec/units.toml)")
    ax.set_ylabel("frame speedup against sw_best")
    ax.set_title(f"Xrti 2's unit on {rows[0]['scene']} {rows[0]['size']}×{rows[0]['size']} ({frames.DETAILED_MODEL})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write(out: Path, software: dict, rows: list[dict]) -> str:
    out.mkdir(parents=True, exist_ok=True)
    front = pareto(rows)
    with open(out / "xrti2_designs.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, list(rows[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    text = markdown(software, rows, front)
    (out / "xrti2.md").write_text(text)
    plot(out / "xrti2_pareto.png", rows, front)
    return text
