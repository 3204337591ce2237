"""The wheel's platform tag comes from the glibc symbol versions the FMU binary imports (fmu_build/wheel_tag.py)."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from reflexwalk.fmu_build.wheel_tag import ElfNeeds, WheelTagError, manylinux_tag, read_elf_needs

ROOT = Path(__file__).resolve().parents[2]


def test_reader_agrees_with_objdump() -> None:
    """Same GLIBC_X.Y set as `objdump -T` (its version column of the undefined symbols) for the built binary."""
    from reflexwalk.fmu_build import cmake_build_dir
    from reflexwalk.resources import default_fmu_path

    if shutil.which("objdump") is None:
        pytest.skip("objdump (binutils) not installed")
    default_fmu_path()
    binary = cmake_build_dir(ROOT / "build") / "NeuromuscularController.so"
    table = subprocess.run(["objdump", "-T", str(binary)], capture_output=True, text=True, check=True).stdout
    objdump = {m for line in table.splitlines() if "*UND*" in line for m in re.findall(r"GLIBC_[0-9.]+", line)}
    needs = read_elf_needs(binary.read_bytes())
    assert objdump and {v for v in needs.versions if v.startswith("GLIBC_")} == objdump
    assert needs.arch == "x86_64" and set(needs.libraries) <= {"libc.so.6", "libm.so.6"}


def test_reader_on_a_system_library() -> None:
    """The interpreter's own ELF: 64-bit little-endian x86_64 parsed, its glibc at most this machine's."""
    import os
    import sys

    data = Path(os.path.realpath(sys.executable)).read_bytes()
    if data[:4] != b"\x7fELF":
        pytest.skip("not an ELF interpreter")
    needs = read_elf_needs(data)
    libc = tuple(int(x) for x in os.confstr("CS_GNU_LIBC_VERSION").split()[1].split(".")[:2])
    assert "libc.so.6" in needs.libraries and (2, 0) < needs.glibc <= libc


@pytest.mark.parametrize(("versions", "arch", "tag"), [
    (("GLIBC_2.2.5", "GLIBC_2.14", "GLIBC_2.29"), "x86_64", "manylinux_2_29_x86_64"),
    (("GLIBC_2.2.5", "GLIBC_2.17"), "x86_64", "manylinux_2_17_x86_64.manylinux2014_x86_64"),
    (("GLIBC_2.2.5",), "x86_64", "manylinux_2_5_x86_64.manylinux1_x86_64"),  # PEP 600 floor for x86_64
    (("GLIBC_2.17",), "aarch64", "manylinux_2_17_aarch64.manylinux2014_aarch64"),
    (("GLIBC_2.12",), "aarch64", "manylinux_2_17_aarch64.manylinux2014_aarch64"),  # no older aarch64 tag
    (("GLIBC_2.12",), "x86_64", "manylinux_2_12_x86_64.manylinux2010_x86_64"),
])
def test_tag_names_the_newest_glibc(versions: tuple[str, ...], arch: str, tag: str) -> None:
    assert manylinux_tag(ElfNeeds(arch=arch, libraries=("libc.so.6", "libm.so.6"), versions=versions)) == tag


def test_refuses_what_manylinux_does_not_allow() -> None:
    with pytest.raises(WheelTagError, match="libfoo.so.1"):
        manylinux_tag(ElfNeeds(arch="x86_64", libraries=("libc.so.6", "libfoo.so.1"), versions=("GLIBC_2.17",)))
    with pytest.raises(WheelTagError, match="GLIBC_PRIVATE"):
        manylinux_tag(ElfNeeds(arch="x86_64", libraries=("libc.so.6",), versions=("GLIBC_2.17", "GLIBC_PRIVATE")))
    with pytest.raises(WheelTagError, match="not an ELF"):
        read_elf_needs(b"MZ not a shared object")
