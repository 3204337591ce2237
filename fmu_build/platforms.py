"""Cross-compile the controller FMU for the desktop platforms with ``zig cc`` and package them in one FMU.

``build_fmu_platforms(build_dir, names)`` writes ``build_dir/NeuromuscularController.fmu`` with one binary
per platform in ``binaries/<platform>/`` next to the ``sources/`` (``reflexwalk build --platforms all``).
The native build (build.py, CMake with the system compiler) stays the default: it is fast and needs no
cross toolchain. ``zig`` comes from the PyPI package ``ziglang`` (extra ``platforms``).

The compiler flags are those of controller_c/CMakeLists.txt for a Release build: C99, ``-O3 -DNDEBUG``,
``-Wall -Wextra -Wpedantic -Werror``, hidden visibility (only the ``FMI2_Export`` functions are exported),
link-time optimisation (Linux targets). The results must be the same bits on every platform, so:

- no ``-ffast-math`` and an explicit baseline CPU (``-mcpu=baseline``: zig would otherwise tune for the
  build machine);
- ``-ffp-contract=off``: clang (which zig is) contracts ``a * b + c`` into one fused multiply-add within an
  expression by default wherever the CPU has FMA, which every aarch64 CPU has; that changes the rounding.
  GCC on x86-64 without ``-march`` never contracts, so with contraction off every build computes what the
  native one does;
- ``linux64`` and ``aarch64-linux`` link against glibc 2.17 (zig's ``-target ...-gnu.2.17`` stubs), so the
  library loads on RHEL/Alma 7 and 8, Ubuntu 18.04 and newer; at run time the math functions (exp, log, sin,
  cos) are those of the loading system's C library. On Windows zig links its own implementations of them
  into the DLL, which differ from glibc's in the last bit for some arguments (docs/controller.md,
  "Platforms", gives the measured effect).
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import subprocess
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .build import (
    CONTROLLER_DIR,
    FMU_C_SOURCES,
    FMU_NAME,
    SOURCE_DIR,
    FmuBuildError,
    _locked,
    _package,
    fmi2_headers_dir,
    inputs_hash,
    write_generated,
)
from .variables import MODEL_IDENTIFIER

DRIVER_SOURCE = CONTROLLER_DIR / "bench" / "drive_fmu.c"


@dataclass(frozen=True)
class Platform:
    """One FMI platform: its ``binaries/`` folder name, the zig target triple and the library suffix."""

    name: str
    zig_target: str
    suffix: str
    fmi3_name: str  # FMI 3.0 platform tuple (section 2.5.1.4.1), the binaries/ folder of the FMI 3 twin

    @property
    def library_name(self) -> str:
        return MODEL_IDENTIFIER + self.suffix

    @property
    def executable_suffix(self) -> str:
        return ".exe" if self.suffix == ".dll" else ""


#: The platforms of ``--platforms all``. Folder names: FMI 2.0.4, section 2.3 "FMU Distribution", names
#: win64, linux64 and darwin64 for 64-bit x86 and, for any other platform, the FMI 3.0 platform tuples
#: (FMI 3.0, section 2.5.1.4.1), hence aarch64-linux and aarch64-darwin.
PLATFORMS: tuple[Platform, ...] = (
    Platform("linux64", "x86_64-linux-gnu.2.17", ".so", "x86_64-linux"),
    Platform("aarch64-linux", "aarch64-linux-gnu.2.17", ".so", "aarch64-linux"),
    Platform("win64", "x86_64-windows-gnu", ".dll", "x86_64-windows"),
    Platform("darwin64", "x86_64-macos.11.0", ".dylib", "x86_64-darwin"),
    Platform("aarch64-darwin", "aarch64-macos.11.0", ".dylib", "aarch64-darwin"),
)
PLATFORM_NAMES: tuple[str, ...] = tuple(p.name for p in PLATFORMS)

#: Flags of every compile, mirroring CMakeLists.txt (Release) plus the bitwise rules of the module doc.
COMMON_FLAGS: tuple[str, ...] = ("-mcpu=baseline", "-std=c99", "-O3", "-DNDEBUG", "-ffp-contract=off",
                                 "-Wall", "-Wextra", "-Wpedantic", "-Werror")


#: Reproducible binaries (issue 28): no debug information (zig cc emits DWARF by default), symbols
#: stripped at link time, and the build folders mapped to fixed names in anything that still records a path,
#: so two builds from the same sources in different folders give the same bytes.
RELEASE_FLAGS: tuple[str, ...] = ("-g0",)
RELEASE_LINK_FLAGS: tuple[str, ...] = ("-s",)


def _prefix_maps(source_dir: Path, generated_dir: Path) -> list[str]:
    return [f"-ffile-prefix-map={source_dir}=src", f"-ffile-prefix-map={generated_dir}=generated",
            f"-ffile-prefix-map={fmi2_headers_dir()}=fmi"]


def _install_name(p: Platform) -> list[str]:
    """A Mach-O dylib records its install name, by default the output path: a fixed one instead."""
    return [f"-Wl,-install_name,@rpath/{p.library_name}"] if "macos" in p.zig_target else []


def platform(name: str) -> Platform:
    for p in PLATFORMS:
        if p.name == name:
            return p
    raise FmuBuildError(f"unknown platform {name!r}; expected one of {', '.join(PLATFORM_NAMES)} or 'all'")


def parse_platforms(spec: str) -> tuple[Platform, ...]:
    """``all`` or a comma-separated list of platform names (``linux64,win64``), in the order of PLATFORMS."""
    if spec.strip() == "all":
        return PLATFORMS
    names = {n.strip() for n in spec.split(",") if n.strip()}
    if not names:
        raise FmuBuildError(f"--platforms {spec!r}: expected 'all' or names from {', '.join(PLATFORM_NAMES)}")
    chosen = [platform(n) for n in names]
    return tuple(p for p in PLATFORMS if p in chosen)


def zig_available() -> bool:
    return importlib.util.find_spec("ziglang") is not None


def zig_command() -> list[str]:
    """``python -m ziglang`` of the running interpreter (the PyPI package ships the zig binary)."""
    if not zig_available():
        raise FmuBuildError("cross-compiling needs zig: pip install 'reflexwalk[platforms]' (PyPI ziglang)")
    return [sys.executable, "-m", "ziglang"]


def _zig_cc(args: list[str], what: str) -> None:
    # zig caches compiled C libraries (glibc stubs, mingw CRT) in its global cache; keep it per user
    result = subprocess.run(zig_command() + ["cc", *args], capture_output=True, text=True)
    if result.returncode != 0:
        raise FmuBuildError(f"{what} failed (exit {result.returncode}): zig cc {' '.join(args)}\n"
                            f"{result.stdout}\n{result.stderr}")


def _includes(generated_dir: Path, source_dir: Path = SOURCE_DIR) -> list[str]:
    # the FMI standard headers as system headers: clang flags their `()` callback prototypes (fmi3)
    return [f"-I{source_dir}", f"-I{generated_dir}", "-isystem", str(fmi2_headers_dir())]


#: Generated C files (in the generated directory, not in controller_c/src).
GENERATED_C = frozenset({"rw_variables.c", "rw_fmi3_variables.c"})


def compile_library(p: Platform, generated_dir: Path, out: Path, c_sources: Sequence[str] = FMU_C_SOURCES,
                    source_dir: Path = SOURCE_DIR) -> Path:
    """The FMU binary for platform p from c_sources (FMI 2 by default; generated files from generated_dir, the
    others from source_dir), reproducible: the same bytes from the same sources in any folders."""
    sources = [str(generated_dir / s if s in GENERATED_C else source_dir / s) for s in c_sources]
    out.parent.mkdir(parents=True, exist_ok=True)
    linux = "linux" in p.zig_target
    # LTO as in CMakeLists.txt where zig's linker supports it (ELF); it changes no result, only speed:
    # zig 0.17 cannot link LTO objects for Mach-O and fails on its mingw libc with LTO for Windows
    lto = ["-flto"] if linux else []
    _zig_cc(["-target", p.zig_target, *COMMON_FLAGS, *RELEASE_FLAGS, *_prefix_maps(source_dir, generated_dir),
             "-fvisibility=hidden", *lto, "-shared", "-fPIC", *_includes(generated_dir, source_dir), *sources,
             *RELEASE_LINK_FLAGS, *_install_name(p), "-o", str(out), *(["-lm"] if linux else [])],
            f"zig cc for {p.name}")
    return out


def compile_driver(p: Platform, generated_dir: Path, out: Path) -> Path:
    """controller_c/bench/drive_fmu.c for platform p (the harness that steps a binary on a scripted input)."""
    out.parent.mkdir(parents=True, exist_ok=True)
    link = ["-ldl"] if "linux" in p.zig_target else []
    _zig_cc(["-target", p.zig_target, *COMMON_FLAGS, *_includes(generated_dir), str(DRIVER_SOURCE),
             "-o", str(out), *link], f"zig cc of the driver for {p.name}")
    return out


def platforms_stamp(platforms: Sequence[Platform], drivers: bool = False) -> str:
    """The inputs hash of build.py (so the native build counts this FMU as current), then the platforms."""
    h = hashlib.sha256(" ".join(p.zig_target for p in platforms).encode())
    h.update(str(zig_command()).encode())
    h.update(b"drivers" if drivers else b"")
    return f"{inputs_hash()} platforms-{h.hexdigest()[:16]}"


def build_fmu_platforms(build_dir: Path = Path("build"), platforms: Sequence[Platform] = PLATFORMS,
                        force: bool = False, drivers: bool = False) -> Path:
    """Build ``build_dir/NeuromuscularController.fmu`` with a binary for each platform (skipped if unchanged).

    With ``drivers``, also builds ``build_dir/platforms/<name>/rw_drive[.exe]`` for each platform.
    Raises FmuBuildError with the compiler output if a compile fails.
    """
    build_dir = Path(build_dir).resolve()
    fmu_path = build_dir / FMU_NAME
    stamp = build_dir / (FMU_NAME + ".sha256")
    work = build_dir / "platforms"
    with _locked(build_dir / ".fmu_build.lock"):
        digest = platforms_stamp(platforms, drivers)
        if not force and fmu_path.exists() and stamp.exists() and stamp.read_text().strip() == digest:
            return fmu_path
        generated = write_generated(build_dir / "fmu" / "generated")
        binaries: dict[str, Path] = {}
        for p in platforms:
            binaries[p.name] = compile_library(p, generated["table"].parent, work / p.name / p.library_name)
            if drivers:
                compile_driver(p, generated["table"].parent, work / p.name / ("rw_drive" + p.executable_suffix))
        partial = build_dir / (FMU_NAME + f".partial-{os.getpid()}")
        _package(partial, generated, binaries)
        os.replace(partial, fmu_path)
        stamp.write_text(digest + "\n")
        return fmu_path
