"""The cross-compiled FMU (``reflexwalk build --platforms all``): one binary per desktop platform.

Each binary is checked statically (file format and architecture from its header, exported symbols, for
Linux the newest glibc symbol version) and, where this machine can run it, dynamically: the driver
controller_c/bench/drive_fmu.c, built for the same platform, steps the binary on a scripted input
sequence; linux64 runs natively, win64 under wine, aarch64-linux under qemu-user, and each must print
bitwise the same torques as the native CMake build. The darwin binaries cannot be run here (no macOS
emulator on Linux): they are checked statically only.
"""

from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

from reflexwalk.fmu_build.build import SOURCE_DIR, cmake_build_dir, fmi2_headers_dir, write_generated
from reflexwalk.fmu_build.fmi3 import build_fmu3, build_fmu3_platforms
from reflexwalk.fmu_build.platforms import (
    PLATFORMS,
    Platform,
    build_fmu_platforms,
    compile_driver,
    compile_library,
    platform,
    zig_available,
)
from reflexwalk.fmu_build.variables import MODEL_IDENTIFIER

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "build" / "platforms"
NATIVE = BUILD / "native"  # the CMake builds (system compiler) that the cross builds are compared with
STEPS = 3000  # three cycles of the driver's 1 s input script
AARCH64_SYSROOT = Path("/usr/aarch64-linux-gnu")  # Debian libc6-arm64-cross, for qemu-aarch64 -L

# Cross-building five platforms with zig takes minutes while zig's cache is cold (a fresh machine), so these run
# on request, not in `make test` (issue 29 item 5): `.venv/bin/python -m pytest -m slow tests/fmu/test_platforms.py`;
# .ci/run runs them after the default suite.
pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not zig_available(),
                                 reason="zig not installed (pip install 'reflexwalk[platforms]', PyPI ziglang)")]


@pytest.fixture(scope="module")
def platform_fmu() -> Path:
    return build_fmu_platforms(BUILD, PLATFORMS, drivers=True)


def _binary(p: Platform) -> Path:
    return BUILD / "platforms" / p.name / p.library_name


def _driver(p: Platform) -> Path:
    return BUILD / "platforms" / p.name / ("rw_drive" + p.executable_suffix)


def _tool(*names: str) -> str:
    for name in names:
        found = shutil.which(name)
        if found:
            return found
    pytest.skip(f"none of {', '.join(names)} on PATH (.ci/run installs the Debian package llvm)")


def _expected_exports(version: int = 2) -> set[str]:
    """Every function the FMI header fmi<version>Functions.h declares with FMI<version>_Export."""
    header = (fmi2_headers_dir() / f"fmi{version}Functions.h").read_text()
    names = set(re.findall(rf"FMI{version}_Export\s+fmi{version}\w+TYPE\s+(fmi{version}\w+)\s*;", header))
    assert len(names) > 40, f"could not parse fmi{version}Functions.h"
    return names


def _header_kind(path: Path) -> tuple[str, str]:
    """(format, architecture) read from the file header: ELF e_machine, PE machine, Mach-O cputype."""
    data = path.read_bytes()[:4096]
    if data[:4] == b"\x7fELF":
        machine = struct.unpack_from("<H", data, 18)[0]
        return "elf", {62: "x86_64", 183: "aarch64"}.get(machine, hex(machine))
    if data[:2] == b"MZ":
        pe = struct.unpack_from("<I", data, 0x3C)[0]
        assert data[pe:pe + 4] == b"PE\0\0"
        machine = struct.unpack_from("<H", data, pe + 4)[0]
        characteristics = struct.unpack_from("<H", data, pe + 22)[0]
        assert characteristics & 0x2000, "PE image is not a DLL"
        return "pe", {0x8664: "x86_64", 0xAA64: "aarch64"}.get(machine, hex(machine))
    if data[:4] == b"\xcf\xfa\xed\xfe":  # MH_MAGIC_64, little endian
        cputype, _, filetype = struct.unpack_from("<iiI", data, 4)
        assert filetype == 6, "Mach-O file is not a dylib (MH_DYLIB)"
        return "macho", {0x01000007: "x86_64", 0x0100000C: "aarch64"}.get(cputype, hex(cputype))
    return "unknown", data[:4].hex()


EXPECTED_KIND = {
    "linux64": ("elf", "x86_64"),
    "aarch64-linux": ("elf", "aarch64"),
    "win64": ("pe", "x86_64"),
    "darwin64": ("macho", "x86_64"),
    "aarch64-darwin": ("macho", "aarch64"),
}


def _exports(p: Platform, path: Path | None = None) -> set[str]:
    path = _binary(p) if path is None else path
    kind = _header_kind(path)[0]
    if kind == "pe":
        out = subprocess.run([_tool("llvm-objdump", "llvm-objdump-16", "llvm-objdump-14"), "-p", str(path)],
                             capture_output=True, text=True, check=True).stdout
        table = out.split("Export Table:", 1)
        assert len(table) == 2, out
        # rows of the export table: "  <ordinal>  <rva>  <name>"
        return {m.group(1) for m in re.finditer(r"^\s+\d+\s+0x[0-9a-f]+\s+(\S+)$", table[1], re.MULTILINE)}
    if kind == "macho":  # what dyld can bind: the export trie; C names carry a leading underscore
        out = subprocess.run([_tool("llvm-objdump", "llvm-objdump-16", "llvm-objdump-14"), "--macho",
                              "--exports-trie", str(path)], capture_output=True, text=True, check=True).stdout
        names = re.findall(r"^0x[0-9A-Fa-f]+\s+_(\S+)", out, re.MULTILINE)
        assert names, out
        return set(names)
    nm = _tool("llvm-nm", "llvm-nm-16", "llvm-nm-14")
    out = subprocess.run([nm, "-D", "--defined-only", str(path)], capture_output=True, text=True,
                         check=True).stdout
    return {line.split()[-1] for line in out.splitlines() if line.strip()}


def test_fmu_holds_every_platform_and_the_sources(platform_fmu: Path) -> None:
    names = set(zipfile.ZipFile(platform_fmu).namelist())
    for p in PLATFORMS:
        assert f"binaries/{p.name}/{p.library_name}" in names
    assert "sources/fmi2_glue.c" in names and "sources/rw_variables.c" in names
    assert "modelDescription.xml" in names


@pytest.mark.parametrize("name", [p.name for p in PLATFORMS])
def test_binary_format_and_architecture(platform_fmu: Path, name: str) -> None:
    assert _header_kind(_binary(platform(name))) == EXPECTED_KIND[name]


@pytest.mark.parametrize("name", [p.name for p in PLATFORMS])
def test_binary_exports_exactly_the_fmi2_functions(platform_fmu: Path, name: str) -> None:
    _assert_exports(platform(name), _binary(platform(name)), 2)


def _assert_exports(p: Platform, path: Path, version: int) -> None:
    exports = _exports(p, path)
    if "darwin" in p.name:
        # zig's Mach-O linker puts the two symbols it defines for every dylib (the Mach-O header and the
        # DSO handle, no code) into the export trie; nothing else besides the FMI functions is exported
        exports -= {"_mh_dylib_header", "__dso_handle"}
    assert exports == _expected_exports(version)


@pytest.mark.parametrize("name", ["linux64", "aarch64-linux"])
def test_linux_binary_needs_no_glibc_newer_than_2_17(platform_fmu: Path, name: str) -> None:
    objdump = _tool("llvm-objdump", "llvm-objdump-16", "llvm-objdump-14")
    out = subprocess.run([objdump, "-T", str(_binary(platform(name)))], capture_output=True, text=True,
                         check=True).stdout
    versions = {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+[0-9])", out)}
    assert versions, out  # it does use glibc (malloc, exp, ...): the check looked at the right table
    assert max(versions) <= (2, 17), f"needs GLIBC_{'.'.join(map(str, max(versions)))}"


def _drive(command: list[str], env: dict[str, str] | None = None) -> list[str]:
    result = subprocess.run(command, capture_output=True, text=True, env=env, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    lines = [line.strip() for line in result.stdout.splitlines() if line.strip()]
    assert len(lines) == STEPS, result.stderr[-2000:]
    return lines


@pytest.fixture(scope="module")
def native_torques(platform_fmu: Path) -> list[str]:
    """The native CMake build (system compiler, native glibc) stepped by the linux64 driver."""
    from reflexwalk.fmu_build import build_fmu

    # a build directory of its own: build/NeuromuscularController.fmu may be a --platforms build
    build_fmu(NATIVE)
    native_so = cmake_build_dir(NATIVE) / f"{MODEL_IDENTIFIER}.so"
    return _drive([str(_driver(platform("linux64"))), str(native_so), str(STEPS)])


def test_driver_script_exercises_the_controller(native_torques: list[str]) -> None:
    # the torques change from step to step and over the cycles (a stuck model would repeat one line)
    assert len(set(native_torques)) > STEPS // 2


def test_linux64_cross_build_gives_the_native_torques_bitwise(native_torques: list[str]) -> None:
    got = _drive([str(_driver(platform("linux64"))), str(_binary(platform("linux64"))), str(STEPS)])
    assert got == native_torques


#: The win64 DLL carries zig's own exp, log, sin and cos (it imports no math function from the Windows C
#: runtime), which differ from glibc's in the last bit for some arguments; one-ulp differences then grow
#: through the muscle dynamics. Measured over the 3 s script: 240 of 18000 torques differ, by at most
#: 5.6e-13 N m (8.7e-13 relative). Bound: 1e-9 of the largest torque, 2000 times the measured difference
#: and far below any physical meaning (1e-7 N m), yet a wrong build (other flags, FMA) fails it.
WIN64_RELATIVE_TOLERANCE = 1e-9


def _doubles(lines: list[str]) -> np.ndarray:
    raw = bytes.fromhex("".join(line.replace(" ", "") for line in lines))
    return np.frombuffer(raw, dtype=">f8").reshape(len(lines), 6)


def test_win64_under_wine_gives_the_linux64_torques(native_torques: list[str]) -> None:
    wine = shutil.which("wine") or shutil.which("wine64")
    if wine is None:
        pytest.skip("wine not installed (.ci/run installs the Debian packages wine wine64)")
    prefix = BUILD / "wineprefix"  # created on the first run (~20 s), then reused
    env = dict(os.environ, WINEPREFIX=str(prefix), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=")
    p = platform("win64")
    got, expected = _doubles(_drive([wine, str(_driver(p)), str(_binary(p)), str(STEPS)], env)), \
        _doubles(native_torques)
    assert np.all(np.isfinite(got))
    scale = np.max(np.abs(expected))
    np.testing.assert_allclose(got, expected, rtol=0, atol=WIN64_RELATIVE_TOLERANCE * scale)
    # most steps are still bitwise equal: the difference is last-bit rounding, not another model
    assert np.mean(got == expected) > 0.9


def test_aarch64_under_qemu_gives_the_linux64_torques_bitwise(native_torques: list[str]) -> None:
    qemu = shutil.which("qemu-aarch64") or shutil.which("qemu-aarch64-static")
    if qemu is None or not (AARCH64_SYSROOT / "lib" / "ld-linux-aarch64.so.1").exists():
        pytest.skip("qemu-aarch64 or the aarch64 glibc missing (.ci/run installs qemu-user libc6-arm64-cross)")
    p = platform("aarch64-linux")
    got = _drive([qemu, "-L", str(AARCH64_SYSROOT), str(_driver(p)), str(_binary(p)), str(STEPS)])
    assert got == native_torques


def test_driver_builds_for_the_darwin_targets(platform_fmu: Path, tmp_path: Path) -> None:
    # macOS binaries cannot run here; at least the harness must compile and link against their SDK stubs
    for name in ("darwin64", "aarch64-darwin"):
        out = compile_driver(platform(name), BUILD / "fmu" / "generated", tmp_path / name / "rw_drive")
        assert _header_kind_exe(out) == ("macho", EXPECTED_KIND[name][1])


def _header_kind_exe(path: Path) -> tuple[str, str]:
    data = path.read_bytes()[:32]
    assert data[:4] == b"\xcf\xfa\xed\xfe"
    cputype, _, filetype = struct.unpack_from("<iiI", data, 4)
    assert filetype == 2  # MH_EXECUTE
    return "macho", {0x01000007: "x86_64", 0x0100000C: "aarch64"}[cputype]


@pytest.mark.parametrize("name", ["darwin64", "aarch64-darwin"])
def test_darwin_binary_loads_on_macos_11(platform_fmu: Path, name: str) -> None:
    objdump = _tool("llvm-objdump", "llvm-objdump-16", "llvm-objdump-14")
    out = subprocess.run([objdump, "--macho", "--private-headers", str(_binary(platform(name)))],
                         capture_output=True, text=True, check=True).stdout
    minos = re.findall(r"^\s*minos\s+([0-9.]+)", out, re.MULTILINE)
    assert minos, out
    assert tuple(int(x) for x in minos[0].split(".")) <= (11, 0)


# ---- the FMI 3.0 twin, cross-compiled the same way (binaries/<platform tuple>/)


@pytest.fixture(scope="module")
def platform_fmu3() -> Path:
    return build_fmu3_platforms(BUILD, PLATFORMS)


def _binary3(p: Platform) -> Path:
    return BUILD / "fmu3" / "platforms" / p.fmi3_name / p.library_name


def test_fmi3_fmu_holds_every_platform_tuple(platform_fmu3: Path) -> None:
    names = set(zipfile.ZipFile(platform_fmu3).namelist())
    assert {f"binaries/{p.fmi3_name}/{p.library_name}" for p in PLATFORMS} <= names
    assert "sources/buildDescription.xml" in names


@pytest.mark.parametrize("name", [p.name for p in PLATFORMS])
def test_fmi3_binary_format_and_exports(platform_fmu3: Path, name: str) -> None:
    p = platform(name)
    assert _header_kind(_binary3(p)) == EXPECTED_KIND[name]
    _assert_exports(p, _binary3(p), 3)


def test_fmi3_linux64_cross_build_gives_the_native_outputs_bitwise(platform_fmu3: Path) -> None:
    # the FMI 3 glue runs on linux64 through fmpy; the other platforms run the same core (checked above
    # through the FMI 2 driver under wine and qemu)
    from fmu_driver import scripted_inputs
    from test_fmi3 import Controller3

    u = scripted_inputs(300)
    cross, native = Controller3(platform_fmu3, "cross"), Controller3(build_fmu3(NATIVE), "native")
    cross.start(u[0])
    native.start(u[0])
    np.testing.assert_array_equal(cross.run(u), native.run(u))
    cross.close()
    native.close()


@pytest.mark.slow  # two cross-builds from scratch: 30-80 s, over the default suite's budget (issue 29 item 5)
def test_linux64_binary_is_reproducible_and_carries_no_paths(tmp_path: Path) -> None:
    """Issue 28 item 4: the same sources built in two different folders (sources and generated files copied
    to each) give byte-identical linux64 binaries without debug sections or build paths (about 15 s)."""
    p = platform("linux64")
    binaries = []
    for folder in ("first", "second_build_folder"):
        root = tmp_path / folder
        shutil.copytree(SOURCE_DIR, root / "src")
        generated = write_generated(root / "generated")["table"].parent
        binaries.append(compile_library(p, generated, root / "out" / p.library_name, source_dir=root / "src"))
    first, second = (b.read_bytes() for b in binaries)
    assert first == second
    for needle in (str(tmp_path), str(ROOT), str(fmi2_headers_dir()), str(Path.home())):
        assert needle.encode() not in first, needle
    sections = subprocess.run([_tool("llvm-readelf", "readelf"), "-S", "-W", str(binaries[0])], capture_output=True,
                              text=True, check=True).stdout
    assert ".debug" not in sections and ".symtab" not in sections, sections
