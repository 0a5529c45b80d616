"""Jobs for tests/test_parallel.py, importable by the workers (they get this directory on PYTHONPATH)."""
from __future__ import annotations

import os
from pathlib import Path


def square(job):
    """(job, job squared, the worker's pid)."""
    return job, job * job, os.getpid()


def fail(job):
    raise ValueError(f"job {job} fails")


def die_once(job):
    """job * 10; the first time job 'victim' runs (no marker file yet) it kills its worker process mid-job.
    Every start is logged, so the test can see the job ran twice and was counted once."""
    value, victim, directory = job
    directory = Path(directory)
    with open(directory / "starts", "a") as log:
        log.write(f"{value}\n")
    marker = directory / "killed"
    if value == victim and not marker.exists():
        marker.write_text(str(os.getpid()))
        os._exit(1)
    return value * 10


def render_tile_dying_once(job):
    """xrti.render.cli.run_variant(tile); the first time a tile marked as the victim runs, its worker
    process dies after the tile's Spike run, before a result is returned. Every start is logged."""
    from xrti.render import cli

    tile, victim, directory = job
    directory = Path(directory)
    with open(directory / "starts", "a") as log:
        log.write(f"{victim}\n")
    result = cli.run_variant(tile)
    marker = directory / "killed"
    if victim and not marker.exists():
        marker.write_text(str(os.getpid()))
        os._exit(1)
    return result
