"""The platform tag a wheel carrying the controller FMU needs, read from the FMU's own Linux binaries.

The Python code of reflexwalk is pure; the only binary is the FMU's shared library. pip installs a wheel
tagged `manylinux_X_Y_<arch>` (PEP 600) on any Linux whose glibc is at least X.Y, so the tag must name the
newest glibc symbol version the binary actually imports (what `objdump -T` lists as GLIBC_X.Y), never the
glibc of the build machine. The binary may also depend only on the libraries every manylinux system has.

The ELF reading below follows the System V gABI (section headers, SHT_DYNAMIC) and the GNU symbol
versioning extension (SHT_GNU_verneed: Elf_Verneed / Elf_Vernaux records), nothing more.
"""

from __future__ import annotations

import re
import struct
import zipfile
from dataclasses import dataclass
from pathlib import Path

SHT_DYNAMIC = 6
SHT_GNU_VERNEED = 0x6FFFFFFE
DT_NEEDED = 1

#: e_machine -> the architecture name in manylinux tags (ppc64 is split by byte order below)
MACHINES = {3: "i686", 40: "armv7l", 62: "x86_64", 183: "aarch64", 22: "s390x", 243: "riscv64"}

#: Libraries every manylinux system provides (PEP 600 defers to the manylinux2014 policy's list)
MANYLINUX_LIBS = frozenset({
    "libc.so.6", "libm.so.6", "libdl.so.2", "librt.so.1", "libpthread.so.0", "libgcc_s.so.1", "libstdc++.so.6",
    "libnsl.so.1", "libutil.so.1", "libresolv.so.2", "ld-linux-x86-64.so.2", "ld-linux-aarch64.so.1",
    "ld-linux.so.2",
})

#: PEP 600 / pip: the oldest glibc a manylinux tag can name per architecture (manylinux1 for x86, else 2014)
OLDEST_GLIBC = {"x86_64": (2, 5), "i686": (2, 5)}
LEGACY_ALIASES = {(2, 5): "manylinux1", (2, 12): "manylinux2010", (2, 17): "manylinux2014"}

_GLIBC = re.compile(r"GLIBC_(\d+)\.(\d+)(?:\.\d+)?")


class WheelTagError(RuntimeError):
    """The FMU has no Linux binary, or one that no manylinux tag allows."""


@dataclass(frozen=True)
class ElfNeeds:
    """What a shared library asks of the system that loads it."""

    arch: str
    libraries: tuple[str, ...]  # DT_NEEDED
    versions: tuple[str, ...]  # versioned symbols it imports, e.g. GLIBC_2.29 (objdump -T's version column)

    @property
    def glibc(self) -> tuple[int, int]:
        """The newest GLIBC_X.Y among the imported symbol versions ((0, 0) if none)."""
        found = [(int(m[1]), int(m[2])) for v in self.versions if (m := _GLIBC.fullmatch(v))]
        return max(found, default=(0, 0))


def _cstring(data: bytes, offset: int) -> str:
    return data[offset:data.index(b"\0", offset)].decode("ascii")


def read_elf_needs(data: bytes) -> ElfNeeds:
    """Parse an ELF shared object: architecture, needed libraries, imported symbol versions."""
    if data[:4] != b"\x7fELF":
        raise WheelTagError("not an ELF file")
    wide = data[4] == 2
    order = "<" if data[5] == 1 else ">"
    machine = struct.unpack_from(order + "H", data, 18)[0]
    if wide:
        shoff, = struct.unpack_from(order + "Q", data, 0x28)
        shentsize, shnum = struct.unpack_from(order + "HH", data, 0x3A)
        section, dyn = order + "IIQQQQIIQQ", order + "qQ"
    else:
        shoff, = struct.unpack_from(order + "I", data, 0x20)
        shentsize, shnum = struct.unpack_from(order + "HH", data, 0x2E)
        section, dyn = order + "IIIIIIIIII", order + "iI"
    # (sh_type, sh_offset, sh_size, sh_link, sh_info) of every section
    sections = []
    for i in range(shnum):
        f = struct.unpack_from(section, data, shoff + i * shentsize)
        sections.append((f[1], f[4], f[5], f[6], f[7]))

    def strtab(index: int) -> int:
        return sections[index][1]

    libraries: list[str] = []
    versions: list[str] = []
    for kind, offset, size, link, info in sections:
        if kind == SHT_DYNAMIC:
            step = struct.calcsize(dyn)
            for pos in range(offset, offset + size, step):
                tag, value = struct.unpack_from(dyn, data, pos)
                if tag == DT_NEEDED:
                    libraries.append(_cstring(data, strtab(link) + value))
        elif kind == SHT_GNU_VERNEED:
            pos = offset
            for _ in range(info):  # Elf_Verneed: vn_version, vn_cnt, vn_file, vn_aux, vn_next
                _, count, _, aux, nxt = struct.unpack_from(order + "HHIII", data, pos)
                apos = pos + aux
                for _ in range(count):  # Elf_Vernaux: vna_hash, vna_flags, vna_other, vna_name, vna_next
                    _, _, _, name, anext = struct.unpack_from(order + "IHHII", data, apos)
                    versions.append(_cstring(data, strtab(link) + name))
                    apos += anext
                pos += nxt
    arch = MACHINES.get(machine)
    if machine == 21:
        arch = "ppc64le" if order == "<" else "ppc64"
    if arch is None:
        raise WheelTagError(f"ELF machine {machine}: no manylinux architecture name for it")
    return ElfNeeds(arch=arch, libraries=tuple(libraries), versions=tuple(sorted(set(versions))))


def manylinux_tag(needs: ElfNeeds, where: str = "binary") -> str:
    """`manylinux_X_Y_arch` (plus the legacy alias pip < 20.3 reads) for a binary with these needs."""
    foreign = sorted(set(needs.libraries) - MANYLINUX_LIBS)
    if foreign:
        raise WheelTagError(f"{where}: needs {', '.join(foreign)}, which manylinux systems need not have")
    if "GLIBC_PRIVATE" in needs.versions:
        raise WheelTagError(f"{where}: imports GLIBC_PRIVATE symbols; no manylinux tag allows that")
    glibc = max(needs.glibc, OLDEST_GLIBC.get(needs.arch, (2, 17)))
    tag = f"manylinux_{glibc[0]}_{glibc[1]}_{needs.arch}"
    alias = LEGACY_ALIASES.get(glibc)
    if alias is None or (glibc != (2, 17) and needs.arch not in OLDEST_GLIBC):  # 1 and 2010 were x86 only
        return tag
    return f"{tag}.{alias}_{needs.arch}"


def fmu_linux_binaries(fmu_path: Path) -> dict[str, bytes]:
    """The Linux shared libraries inside an FMU (binaries/linux64, binaries/linux32), by archive name."""
    with zipfile.ZipFile(fmu_path) as z:
        return {n: z.read(n) for n in z.namelist()
                if n.startswith(("binaries/linux64/", "binaries/linux32/")) and n.endswith(".so")}


def wheel_platform_tag(fmu_path: Path) -> str:
    """The platform tag of a wheel shipping this FMU: one manylinux tag per Linux binary in it, `.`-joined."""
    binaries = fmu_linux_binaries(fmu_path)
    if not binaries:
        raise WheelTagError(f"{fmu_path}: no binaries/linux64/*.so in the FMU; cannot tag a Linux wheel")
    tags = sorted({manylinux_tag(read_elf_needs(data), f"{fmu_path}:{name}") for name, data in binaries.items()})
    return ".".join(tags)
