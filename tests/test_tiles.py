"""Image tiles of one frame (xrti/render/tiles.py): the ray tracer's row ranges against one whole run
of the same program, and `rti render --tiles` against the untiled run, serially, on a local pool and
on a real Dask cluster with a worker killed mid-tile (the cluster fixture of tests/test_parallel.py)."""
from __future__ import annotations

import subprocess

import numpy as np
import pytest

import parallel_jobs
from test_parallel import _report_without_wall_times, cluster  # noqa: F401 (a fixture)
from xrti.parallel import jobs
from xrti.render import cli as render_cli
from xrti.render import tiles
from xrti.render.frame import host_program, render_frame
from xrti.render.images import same_bits
from xrti.render.scene import build_scene

pytestmark = pytest.mark.needs("host", "plugin", "examples")

WIDTH, HEIGHT = 12, 10  # not square, and 10 rows do not split evenly into 3 tiles
RANGES = [(0, 3), (3, 3), (6, 4)]


@pytest.fixture(scope="module")
def bunny(tmp_path_factory):
    """(scene, scene image path, work directory) of a small bunny frame."""
    workdir = tmp_path_factory.mktemp("tiles")
    scene = build_scene("bunny", WIDTH, HEIGHT)
    path = workdir / "bunny.scene"
    path.write_bytes(scene.to_bytes())
    return scene, path, workdir


def test_row_ranges_cover_the_image_in_near_equal_parts():
    assert tiles.row_ranges(HEIGHT, 3) == RANGES
    assert tiles.row_ranges(4, 8) == [(0, 1), (1, 1), (2, 1), (3, 1)]  # no empty tiles
    assert tiles.row_ranges(7, 1) == [(0, 7)]
    with pytest.raises(ValueError, match="at least 1 tile"):
        tiles.row_ranges(7, 0)


@pytest.mark.parametrize("variant", ["sw_best", "rti", "rtibvh", "rtitrace"])
def test_tiles_add_up_to_the_whole_frame_on_the_ri5cy_model(bunny, variant):
    """Pixels, the program's counters, the plugin's exit counts, and the in-Spike model's cycles, per
    timing class and per part: each the sum of the tiles' (the frame window is render_row)."""
    scene, path, workdir = bunny
    whole, measured = render_cli.detailed_frame(variant, path, scene.size, workdir, "rv32", quiet=True)
    parts = [render_cli.detailed_frame(variant, path, scene.size, workdir, "rv32", quiet=True, rows=rows)
             for rows in RANGES]
    assert [p[0].rgb.shape[0] for p in parts] == [3, 3, 4]
    joined = tiles.join_frames([frame for frame, _ in parts])
    assert same_bits(joined, whole) and np.array_equal(joined.rgb, whole.rgb)
    assert joined.counters == whole.counters and joined.exits == whole.exits
    assert whole.counters["instret"] > 0 and all(frame.counters["instret"] > 0 for frame, _ in parts)
    joined_measured = tiles.join_measured([m for _, m in parts], [frame.wall_s for frame, _ in parts])
    assert (joined_measured.cycles, joined_measured.leaf_cycles) == (measured.cycles, measured.leaf_cycles)
    assert joined_measured.by_class == measured.by_class and joined_measured.parts == measured.parts


def test_tiles_of_the_counting_and_host_builds_add_up(bunny):
    scene, path, workdir = bunny
    for where in ("profile", "host"):
        whole = render_frame(path, scene.size, "rti", where, workdir)
        joined = tiles.join_frames([render_frame(path, scene.size, "rti", where, workdir, rows=rows) for rows in RANGES])
        assert same_bits(joined, whole) and joined.counters == whole.counters, where


@pytest.mark.parametrize("rows", [("0", "0"), ("10", "1"), ("8", "3"), ("-1", "2"), ("1x", "2"), ("", "1")])
def test_a_row_range_outside_the_image_is_a_clear_error(bunny, rows):
    scene, path, workdir = bunny
    proc = subprocess.run([host_program("sw_best"), path, workdir / "bad.img", *rows], capture_output=True, text=True)
    assert proc.returncode == 2 and "not a range within the image's 10 rows" in proc.stdout


def _render(out, *flags):
    assert render_cli.main(["bunny", "--size", "10", "--variants", "sw_best,rtibvh", "--out", str(out), "--quiet",
                            *flags]) == 0
    return _report_without_wall_times(out)


def _same_pngs(a, b):
    names = sorted(p.name for p in a.glob("*.png"))
    assert names and names == sorted(p.name for p in b.glob("*.png"))
    for name in names:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def test_render_in_tiles_serially_and_on_a_pool_equals_the_whole_frames(tmp_path):
    """The detailed model, the host check and the energy model, as `rti render` runs them by default."""
    whole = _render(tmp_path / "whole")
    assert whole[0]["cycles"] > 0 and whole[0]["host_equal"] is True
    for name, flags in {"serial": ["--tiles", "3"], "pool": ["--tiles", "4", "--jobs", "2"]}.items():
        assert _render(tmp_path / name, *flags) == whole, name
        _same_pngs(tmp_path / "whole", tmp_path / name)


def test_render_in_tiles_on_the_cluster_equals_the_whole_frames(cluster, tmp_path):  # noqa: F811
    whole = _render(tmp_path / "whole", "--cycles", "counted")
    assert _render(tmp_path / "dask", "--cycles", "counted", "--tiles", "3", "--scheduler", cluster) == whole
    _same_pngs(tmp_path / "whole", tmp_path / "dask")


def test_a_tile_whose_dask_worker_dies_is_run_again_and_joined_once(cluster, bunny, tmp_path):  # noqa: F811
    """The second tile's first attempt kills its worker mid-job; the scheduler re-runs it, and the
    joined frame equals the whole run."""
    scene, _, _ = bunny
    job = render_cli.VariantJob("bunny", scene.to_bytes(), scene.size, "rti", "counted", False, "rv32", True)
    tile_jobs = [(render_cli.VariantJob(**{**job.__dict__, "rows": rows}), i == 1, str(tmp_path))
                 for i, rows in enumerate(RANGES)]
    runs = jobs.run(parallel_jobs.render_tile_dying_once, tile_jobs, scheduler=cluster, quiet=True)
    assert (tmp_path / "killed").exists() and (tmp_path / "starts").read_text().split().count("True") == 2
    joined, whole = render_cli.join_tiles(runs), render_cli.run_variant(job)
    assert same_bits(joined.frame, whole.frame) and joined.frame.counters == whole.frame.counters
    assert joined.counts.counters == whole.counts.counters and joined.measured.cycles == whole.measured.cycles
