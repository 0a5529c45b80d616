"""The little of ELF the tools need: checking that a file is a RISC-V ELF, its class and its ISA."""
from __future__ import annotations

import re
import struct
from pathlib import Path

EM_RISCV = 243
SHT_RISCV_ATTRIBUTES = 0x70000003
TAG_FILE, TAG_RISCV_ARCH = 1, 5
STANDARD_ORDER = "imafdc"  # the single-letter extensions a Spike --isa string takes, in canonical order


def _header(path: Path) -> bytes:
    data = Path(path).read_bytes()[:64]
    if len(data) < 52 or data[:4] != b"\x7fELF":
        raise ValueError(f"{path}: not an ELF file")
    if data[5] != 1:
        raise ValueError(f"{path}: not a little-endian ELF")
    if struct.unpack_from("<H", data, 18)[0] != EM_RISCV:
        raise ValueError(f"{path}: not a RISC-V ELF")
    return data


def elf_xlen(path: Path) -> str:
    """'rv32' or 'rv64', from the ELF class; ValueError for anything that is not a RISC-V ELF."""
    elf_class = _header(path)[4]
    if elf_class not in (1, 2):
        raise ValueError(f"{path}: bad ELF class {elf_class}")
    return "rv32" if elf_class == 1 else "rv64"


def _uleb128(data: bytes, at: int) -> tuple[int, int]:
    value = shift = 0
    while True:
        byte = data[at]
        value |= (byte & 0x7F) << shift
        at, shift = at + 1, shift + 7
        if byte < 0x80:
            return value, at


def arch_attribute(path: Path) -> str | None:
    """The Tag_RISCV_arch string of the ELF's .riscv.attributes section (what the assembler and linker
    recorded, e.g. rv32i2p1_m2p0_f2p2_zicsr2p0), or None if it has none."""
    path = Path(path)
    data = path.read_bytes()
    wide = elf_xlen(path) == "rv64"
    shoff = struct.unpack_from("<Q" if wide else "<I", data, 0x28 if wide else 0x20)[0]
    shentsize, shnum = struct.unpack_from("<HH", data, 0x3A if wide else 0x2E)
    for i in range(shnum):
        at = shoff + i * shentsize
        if struct.unpack_from("<I", data, at + 4)[0] != SHT_RISCV_ATTRIBUTES:
            continue
        offset, size = struct.unpack_from("<QQ", data, at + 0x18) if wide else struct.unpack_from("<II", data, at + 0x10)
        section = data[offset:offset + size]
        # format 'A', then subsections: length, vendor "riscv\0", then tagged blocks of attributes
        if section[:1] != b"A":
            raise ValueError(f"{path}: malformed .riscv.attributes section")
        sub = 1
        while sub < len(section):
            length = struct.unpack_from("<I", section, sub)[0]
            vendor_end = section.index(b"\0", sub + 4)
            if section[sub + 4:vendor_end] == b"riscv":
                block = vendor_end + 1
                while block < sub + length:
                    tag, at_size = section[block], block + 1
                    block_length = struct.unpack_from("<I", section, at_size)[0]
                    at = at_size + 4
                    while tag == TAG_FILE and at < block + block_length:
                        attribute, at = _uleb128(section, at)
                        if attribute % 2:  # odd tags hold strings, even ones numbers (the RISC-V psABI)
                            end = section.index(b"\0", at)
                            if attribute == TAG_RISCV_ARCH:
                                return section[at:end].decode()
                            at = end + 1
                        else:
                            _, at = _uleb128(section, at)
                    block += block_length
            sub += length
            if length == 0:
                break
    return None


def elf_isa(path: Path) -> str:
    """The base ISA the ELF was built for, as a Spike --isa string: rv32/rv64 and its standard
    single-letter extensions (rv32imf, rv64imafdc), from Tag_RISCV_arch; Spike enables Zicsr and
    Zifencei with them, and multi-letter extensions (zmmul, x...) are left out. ValueError for an ELF
    without the attribute."""
    arch = arch_attribute(path)
    if not arch or not re.fullmatch(r"rv(32|64)[a-z][a-z0-9_]*", arch):
        raise ValueError(f"{path}: no RISC-V arch attribute (.riscv.attributes Tag_RISCV_arch) to take the ISA from")
    head, *rest = arch.split("_")
    letters = set(re.findall(r"([a-z])(?:[0-9]+p[0-9]+)?", head[4:]))  # i2p1, or imafc unversioned
    letters |= {part[0] for part in rest if re.fullmatch(r"[a-z]([0-9]+p[0-9]+)?", part)}
    if "g" in letters:
        letters |= set("imafd")
    return head[:4] + "".join(x for x in STANDARD_ORDER if x in letters)
