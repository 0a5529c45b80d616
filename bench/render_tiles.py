#!/usr/bin/env python3
"""`rti render dragon-full --size 128` (the default variants, the detailed in-Spike RI5CY model, rv32imf)
on 1 and 2 local workers, whole frames and image tiles, in one run: wall times and their ratios. Then
one large frame of one variant (bunny 256x256, sw_best), where only tiles give the second worker work.

Each configuration is the whole command (scene preparation and the fp64 reference render included,
which run in the main process before the jobs); the reports must be identical less the wall-clock
fields, and the script says so. Tiles add per-job work (each tile's Spike run loads the whole scene
image), and balance the jobs across the workers. Wall times on a shared machine vary: each figure is
the best of --repeat, next to its CPU seconds (this process and the processes it waited for).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from scene_prep import best, quietly  # noqa: E402

from xrti.render.frame import DEFAULT_VARIANTS  # noqa: E402

WALL_CLOCK_FIELDS = ("wall_s", "instructions_per_s")
CONFIGURATIONS = (("1 worker, whole frames", 1, 1), ("2 workers, whole frames", 2, 1),
                  ("2 workers, 2 tiles per frame", 2, 2), ("2 workers, 4 tiles per frame", 2, 4))
ONE_FRAME = (("1 worker", 1, 1), ("2 workers, 2 tiles", 2, 2), ("2 workers, 4 tiles", 2, 4))


def report(out: Path) -> list[dict]:
    return [{k: v for k, v in row.items() if k not in WALL_CLOCK_FIELDS}
            for row in json.loads((out / "report.json").read_text())]


def table(scene: str, size: int, variants: str, configurations, repeat: int) -> tuple[list[str], bool]:
    """The table of wall and CPU times of `rti render` in each configuration, and whether all reports
    were identical."""
    lines = ["| configuration | flags | wall s | CPU s | wall speedup over the first |", "|---|---|---|---|---|"]
    reports, first = [], None
    for title, jobs, tiles in configurations:
        flags = ["--jobs", str(jobs), "--tiles", str(tiles)]
        with tempfile.TemporaryDirectory(prefix="xrti-bench-") as tmp:
            command = [scene, "--size", str(size), "--variants", variants, "--out", tmp, "--quiet", *flags]
            timed, _ = best(repeat, lambda: quietly(command))
            reports.append(report(Path(tmp)))
        first = first or timed
        lines.append(f"| {title} | `{' '.join(flags)}` | {timed} | {first.wall / timed.wall:.2f}x |")
        print(lines[-1], file=sys.stderr, flush=True)
    return lines, all(r == reports[0] for r in reports)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scene", default="dragon-full")
    parser.add_argument("--size", type=int, default=128)
    parser.add_argument("--variants", default=",".join(DEFAULT_VARIANTS))
    parser.add_argument("--one-frame", default="bunny:256:sw_best", metavar="SCENE:SIZE:VARIANT",
                        help="the single large frame of the second table ('' to skip it)")
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args(argv)
    print(f"`rti render` on the detailed in-Spike RI5CY model, rv32imf, host check on. Machine: {os.cpu_count()} "
          f"cores, load average {os.getloadavg()[0]:.1f} at the start.\n")
    runs = [(args.scene, args.size, args.variants, CONFIGURATIONS)]
    if args.one_frame:
        scene, size, variant = args.one_frame.split(":")
        runs.append((scene, int(size), variant, ONE_FRAME))
    same = True
    for scene, size, variants, configurations in runs:
        lines, identical = table(scene, size, variants, configurations, args.repeat)
        same &= identical
        print(f"`rti render {scene} --size {size} --variants {variants}`; reports (less "
              f"{', '.join(WALL_CLOCK_FIELDS)}) {'identical' if identical else 'DIFFERENT'}:\n\n" + "\n".join(lines) + "\n")
    print(f"Load average {os.getloadavg()[0]:.1f} at the end.")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
