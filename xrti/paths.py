"""Where things are: the repository, its build directory and the toolchain cache."""
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "spec" / "xrti.toml"
VARIANT_TABLE = ROOT / "spec" / "variants.toml"
CYCLES = ROOT / "spec" / "cycles.csv"
BUILD = Path(os.environ.get("XRTI_BUILD", ROOT / "build"))
CACHE = Path(os.environ.get("XRTI_CACHE", Path.home() / ".cache" / "xrti"))

PLUGIN = BUILD / "spike-ext" / "librti.so"
CORE_LIB = BUILD / "host" / "librticore.so"


def core_sources() -> list[Path]:
    """The numeric core's C files, for builds outside the Makefile (tests of host flags)."""
    return sorted((ROOT / "core").glob("*.c"))


def core_includes() -> list[str]:
    """-I flags for the core's headers: core/ and the ones generated from spec/variants.toml (`make gen`)."""
    return [f"-I{ROOT / 'core'}", f"-I{BUILD / 'gen'}"]


def spike_data() -> Path:
    """The pinned Spike wheel's data directory (bin/spike, include/)."""
    import riscv  # the spike wheel's package

    return Path(riscv.__file__).resolve().parent / "data"


def spike_binary() -> Path:
    return spike_data() / "bin" / "spike"
