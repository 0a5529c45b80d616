"""Running programs on the pinned Spike with the Xrti plugin."""
from __future__ import annotations

import json
import os
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from xrti.isa import variants as variant_table
from xrti.isa.elf import elf_isa, elf_xlen
from xrti.paths import PLUGIN, spike_binary

VARIANTS = tuple(variant_table.variants())  # every family's, from spec/variants.toml


@dataclass
class SpikeRun:
    returncode: int
    stdout: str
    stderr: str
    stats: dict | None = None  # the plugin's $RTI_STATS file
    trace: list[dict] = field(default_factory=list)  # one row per rti.s, from $RTI_TRACE

    def hart(self, i: int = 0) -> dict:
        return next(h for h in self.stats["harts"] if h["hart"] == i)


def command(elf, variant: str = "rti", xlen: str | None = None, enable: str = "isa", harts: int = 1,
            log: bool = False, commits: bool = False, memory: str | None = None, extra=(), args=()) -> list[str]:
    """The spike command line, on the ISA the ELF was built for (its arch attribute: rv32imf, rv64imafdc...).
    enable='isa' uses --isa=<base>_x<variant> (CSRs installed); 'extension' uses --extension=<variant>;
    None runs without the plugin. xlen, if given, is what the caller expects the ELF to be. `extra`
    are Spike options; `args` go to the program's main(argc, argv)."""
    if variant not in VARIANTS:
        raise ValueError(f"unknown variant {variant!r}; choose from {', '.join(VARIANTS)}")
    if xlen is not None and elf_xlen(elf) != xlen:
        raise ValueError(f"{elf} is an {elf_xlen(elf)} ELF, not {xlen}")
    base = elf_isa(elf)
    cmd = [str(spike_binary())]
    if enable is not None:
        cmd.append(f"--extlib={PLUGIN}")
    enabled = variant_table.enabled_with(variant)  # with the families it requires (xrtitrace: xrtibvh)
    if enable == "isa":
        cmd.append("_".join([f"--isa={base}", *(variant_table.variants()[v].isa for v in enabled)]))
    elif enable == "extension":
        cmd += [f"--isa={base}", *(f"--extension={v}" for v in enabled)]
    elif enable is None:
        cmd.append(f"--isa={base}")
    else:
        raise ValueError("enable must be 'isa', 'extension' or None")
    if harts != 1:
        cmd.append(f"-p{harts}")
    if memory:
        cmd.append(f"-m{memory}")
    if log:
        cmd.append("-l")
    if commits:
        cmd.append("--log-commits")
    return cmd + list(extra) + [str(elf)] + [str(a) for a in args]


def environment(stats: Path | None = None, trace: Path | None = None, cycles_table: Path | None = None) -> dict:
    """Spike's environment: the run's own statistics and trace files, and the cycle table: the one given,
    else the caller's $RTI_CYCLES, so the plugin charges what xrti.timing.table (and the energy model) reads."""
    env = dict(os.environ)
    for name, value in (("RTI_STATS", stats), ("RTI_TRACE", trace)):
        env.pop(name, None)
        if value is not None:
            env[name] = str(value)
    if cycles_table is not None:
        env["RTI_CYCLES"] = str(cycles_table)
    return env


def _read_trace(path: Path) -> list[dict]:
    lines = path.read_text().splitlines()
    keys = lines[0].split("\t")
    return [dict(zip(keys, line.split("\t"))) for line in lines[1:]]


def run(elf, *, trace: bool = False, cycles_table: Path | None = None, timeout: float = 300, **options) -> SpikeRun:
    """Run `elf` to completion; statistics (and the rti.s trace) come back parsed."""
    with tempfile.TemporaryDirectory(prefix="xrti-spike-") as tmp:
        stats_path, trace_path = Path(tmp) / "stats.json", Path(tmp) / "trace.tsv"
        proc = subprocess.run(command(elf, **options), capture_output=True, text=True, timeout=timeout,
                              env=environment(stats_path, trace_path if trace else None, cycles_table))
        result = SpikeRun(proc.returncode, proc.stdout, proc.stderr)
        if stats_path.exists():
            result.stats = json.loads(stats_path.read_text())
        if trace and trace_path.exists():
            result.trace = _read_trace(trace_path)
    return result
