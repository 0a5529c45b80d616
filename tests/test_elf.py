"""xrti/isa/elf.py on the project's real ELFs: the ISA each was built for, which is what Spike is given."""
from __future__ import annotations

import subprocess

import pytest

from conftest import example
from xrti.isa.elf import arch_attribute, elf_isa
from xrti.render.frame import elf as raytracer_elf
from xrti.sim import spike

pytestmark = pytest.mark.needs("examples")


@pytest.mark.parametrize("program,expected", [
    (lambda: raytracer_elf("sw_best", xlen="rv32"), "rv32imf"),  # no C: the RI5CY model's core
    (lambda: raytracer_elf("sw_best", xlen="rv64"), "rv64imafdc"),
    (lambda: example("single", "rv32"), "rv32imfc"),
    (lambda: example("single", "rv64"), "rv64imafdc"),
])
def test_the_isa_is_the_elfs_arch_attribute(program, expected):
    path = program()
    assert arch_attribute(path).startswith(expected[:4] + "i2p1_m2p0")  # what GCC 12 / gas 2.40 record
    assert elf_isa(path) == expected
    assert f"--isa={expected}_xrti" in spike.command(path, variant="rti")


def test_spike_runs_an_rv32imf_elf_as_rv32imf():
    run = spike.run(raytracer_elf("sw_best", xlen="rv32"), variant="rti")  # no arguments: its usage line
    assert "usage: raytracer" in run.stdout


def test_an_elf_without_the_attribute_or_of_another_xlen_is_a_clear_error(tmp_path):
    stripped = tmp_path / "stripped.elf"
    subprocess.run(["riscv64-unknown-elf-objcopy", "--remove-section=.riscv.attributes", example("single", "rv64"),
                    stripped], check=True)
    assert arch_attribute(stripped) is None
    with pytest.raises(ValueError, match="no RISC-V arch attribute"):
        spike.command(stripped)
    with pytest.raises(ValueError, match="is an rv64 ELF, not rv32"):
        spike.command(example("single", "rv64"), xlen="rv32")
