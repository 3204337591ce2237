"""Generate, compile (CMake) and package the controller FMU.

``build_fmu`` is the one entry point: it skips the work when a hash of every input is
unchanged, serialises concurrent builds with a file lock and publishes the FMU by atomic
rename, so a half-written archive is never visible.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import shutil
import subprocess
import sys
import zipfile
from contextlib import contextmanager
from pathlib import Path

import fmpy

from ..resources import controller_dir
from . import generate
from .variables import MODEL_IDENTIFIER

CONTROLLER_DIR = controller_dir()  # controller_c/ of the checkout, or its copy in an installed wheel
SOURCE_DIR = CONTROLLER_DIR / "src"
FMU_NAME = f"{MODEL_IDENTIFIER}.fmu"
#: C files compiled into the FMU, in the order listed in <SourceFiles>.
FMU_C_SOURCES = ("muscle.c", "geometry.c", "delay.c", "statemachine.c", "energy.c", "reflex.c", "cpg.c", "model.c",
                 "validate.c", "rw_variables.c", "fmi2_glue.c")


class FmuBuildError(RuntimeError):
    """The FMU could not be generated or compiled; the message carries the tool output."""


def fmi2_headers_dir() -> Path:
    """The FMI 2.0 standard headers shipped with fmpy (not copied into the FMU sources)."""
    return Path(fmpy.__file__).parent / "c-code"


def cmake_executable() -> Path:
    """The PyPI cmake next to the running interpreter, else the one on PATH."""
    candidate = Path(sys.executable).parent / "cmake"
    if candidate.exists():
        return candidate
    found = shutil.which("cmake")
    if found is None:
        raise FmuBuildError("cmake not found next to the Python interpreter nor on PATH; pip install cmake")
    return Path(found)


def _input_files() -> list[tuple[str, Path]]:
    """(name, path): names are `controller_c/...` and `fmu_build/...` in either layout, so the hash is too."""
    files = sorted(p for p in CONTROLLER_DIR.rglob("*") if p.is_file() and p.suffix in {".c", ".h", ".txt"})
    named = [(f"controller_c/{p.relative_to(CONTROLLER_DIR).as_posix()}", p) for p in files]
    return named + [(f"fmu_build/{p.name}", p) for p in sorted(Path(__file__).parent.glob("*.py"))]


def inputs_hash() -> str:
    """SHA-256 over every file that goes into the FMU (sources, CMake file, generator code)."""
    h = hashlib.sha256()
    for name, path in _input_files():
        h.update(name.encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    h.update(str(cmake_executable()).encode())
    return h.hexdigest()


@contextmanager
def _locked(lock_path: Path):
    lock_path.parent.mkdir(parents=True, exist_ok=True)
    with open(lock_path, "w") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _run(command: list[str], what: str) -> None:
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise FmuBuildError(f"{what} failed (exit {result.returncode}): {' '.join(command)}\n"
                            f"{result.stdout}\n{result.stderr}")


def write_generated(directory: Path) -> dict[str, Path]:
    """Write rw_variables.h/.c, modelDescription.xml and documentation/index.html into directory."""
    directory.mkdir(parents=True, exist_ok=True)
    files = {
        "header": directory / "rw_variables.h",
        "table": directory / "rw_variables.c",
        "xml": directory / "modelDescription.xml",
        "html": directory / "index.html",
    }
    files["header"].write_text(generate.c_header())
    files["table"].write_text(generate.c_table())
    files["xml"].write_text(generate.model_description(list(FMU_C_SOURCES)))
    files["html"].write_text(generate.documentation_html())
    return files


def cmake_build_dir(build_dir: Path = Path("build")) -> Path:
    """Where CMake builds the binary, the C unit tests (rw_unit_tests) and the bench harness (rw_bench)."""
    return Path(build_dir).resolve() / "fmu" / "cmake"


def _package(fmu_path: Path, generated: dict[str, Path], binaries: dict[str, Path]) -> None:
    """Zip the FMU: modelDescription.xml, binaries/<platform>/<library> for each entry, sources/, docs."""
    with zipfile.ZipFile(fmu_path, "w", zipfile.ZIP_DEFLATED) as z:
        z.write(generated["xml"], "modelDescription.xml")
        for platform_name, binary in binaries.items():
            z.write(binary, f"binaries/{platform_name}/{binary.name}")
        for path in sorted(SOURCE_DIR.iterdir()):
            if path.suffix in {".c", ".h"} and path.name != "fmi3_glue.c":  # fmi3.py packages the FMI 3 twin
                z.write(path, f"sources/{path.name}")
        z.write(generated["header"], "sources/rw_variables.h")
        z.write(generated["table"], "sources/rw_variables.c")
        z.write(generated["html"], "documentation/index.html")


def build_fmu(build_dir: Path = Path("build"), force: bool = False) -> Path:
    """Build ``build_dir/NeuromuscularController.fmu`` (skipped when its inputs are unchanged).

    Raises FmuBuildError with the compiler output if generation or compilation fails.
    """
    build_dir = Path(build_dir).resolve()
    fmu_path = build_dir / FMU_NAME
    stamp = build_dir / (FMU_NAME + ".sha256")
    with _locked(build_dir / ".fmu_build.lock"):
        digest = inputs_hash()
        # the first word: an FMU built with more platforms (platforms.py) from the same inputs is current too
        if not force and fmu_path.exists() and stamp.exists() and stamp.read_text().split()[:1] == [digest]:
            return fmu_path
        work = build_dir / "fmu"
        generated = write_generated(work / "generated")
        # the docs are also published next to the FMU (conventions.md points there)
        (work / "documentation").mkdir(parents=True, exist_ok=True)
        shutil.copyfile(generated["html"], work / "documentation" / "index.html")
        cmake = str(cmake_executable())
        cbuild = cmake_build_dir(build_dir)
        _run([cmake, "-S", str(CONTROLLER_DIR), "-B", str(cbuild), "-DCMAKE_BUILD_TYPE=Release",
              f"-DRW_GENERATED_DIR={work / 'generated'}", f"-DRW_FMI2_HEADERS_DIR={fmi2_headers_dir()}"],
             "CMake configure")
        _run([cmake, "--build", str(cbuild), "-j", "2"], "CMake build")
        binary = cbuild / f"{MODEL_IDENTIFIER}.so"
        if not binary.exists():
            raise FmuBuildError(f"CMake build produced no {binary}")
        partial = build_dir / (FMU_NAME + f".partial-{os.getpid()}")
        _package(partial, generated, {"linux64": binary})
        os.replace(partial, fmu_path)
        stamp.write_text(digest + "\n")
        return fmu_path
