"""Generate, compile (CMake) and package the FMI 3.0 Co-Simulation twin of the controller FMU.

``build_fmu3(build_dir)`` writes ``build_dir/NeuromuscularController_fmi3.fmu``: the same C model and
variable table as the FMI 2 FMU (build.py) behind controller_c/src/fmi3_glue.c, the modelDescription of
generate_fmi3.py, ``binaries/x86_64-linux`` (FMI 3 platform tuple) and ``sources/`` with a
buildDescription.xml. Like build_fmu it skips unchanged inputs, takes the build lock and publishes by
atomic rename.
"""

from __future__ import annotations

import os
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from . import generate, generate_fmi3
from .build import (
    CONTROLLER_DIR,
    SOURCE_DIR,
    FmuBuildError,
    _locked,
    _run,
    cmake_executable,
    fmi2_headers_dir,
    inputs_hash,
)
from .variables import MODEL_IDENTIFIER

if TYPE_CHECKING:
    from .platforms import Platform

FMU3_NAME = f"{MODEL_IDENTIFIER}_fmi3.fmu"
#: The scalar variant (build_fmu3(arrays=False)): the same FMU with every CPG shape knot a scalar, for
#: importers that read arrays element by element (OMSimulator; docs/controller.md "Importers").
FMU3_SCALAR_NAME = f"{MODEL_IDENTIFIER}_fmi3_scalar.fmu"
#: C files of the FMI 3 binary, in the order of sources/buildDescription.xml.
FMU3_C_SOURCES = ("muscle.c", "geometry.c", "delay.c", "statemachine.c", "energy.c", "reflex.c", "cpg.c", "model.c",
                  "validate.c", "rw_variables.c", "rw_fmi3_variables.c", "fmi3_glue.c")
#: FMI 3.0 platform tuple of the native build (section 2.5.1.4.1).
PLATFORM_TUPLE = "x86_64-linux"


def write_generated_fmi3(directory: Path, arrays: bool = True) -> dict[str, Path]:
    """The generated files of the FMI 3 FMU: the shared rw_variables.[ch], the FMI 3 table, the XML files."""
    directory.mkdir(parents=True, exist_ok=True)
    files = {
        "header": directory / "rw_variables.h",
        "table": directory / "rw_variables.c",
        "header3": directory / "rw_fmi3_variables.h",
        "table3": directory / "rw_fmi3_variables.c",
        "xml": directory / "modelDescription.xml",
        "build": directory / "buildDescription.xml",
        "html": directory / "index.html",
    }
    files["header"].write_text(generate.c_header())
    files["table"].write_text(generate.c_table())
    files["header3"].write_text(generate_fmi3.c_header(arrays=arrays))
    files["table3"].write_text(generate_fmi3.c_table(arrays=arrays))
    files["xml"].write_text(generate_fmi3.model_description(list(FMU3_C_SOURCES), arrays=arrays))
    files["build"].write_text(generate_fmi3.build_description(list(FMU3_C_SOURCES)))
    files["html"].write_text(generate_fmi3.documentation_html(arrays=arrays))
    return files


def _package(fmu_path: Path, generated: dict[str, Path], binaries: dict[str, Path]) -> None:
    """Zip the FMI 3 FMU: binaries/<platform tuple>/<library> for each entry, sources/, docs."""
    with zipfile.ZipFile(fmu_path, "w", zipfile.ZIP_DEFLATED) as z:
        z.write(generated["xml"], "modelDescription.xml")
        for platform_tuple, binary in binaries.items():
            z.write(binary, f"binaries/{platform_tuple}/{binary.name}")
        for path in sorted(SOURCE_DIR.iterdir()):
            if path.suffix in {".c", ".h"} and path.name != "fmi2_glue.c":
                z.write(path, f"sources/{path.name}")
        for key in ("header", "table", "header3", "table3"):
            z.write(generated[key], f"sources/{generated[key].name}")
        z.write(generated["build"], "sources/buildDescription.xml")
        z.write(generated["html"], "documentation/index.html")


def build_fmu3(build_dir: Path = Path("build"), force: bool = False, arrays: bool = True) -> Path:
    """Build ``build_dir/NeuromuscularController_fmi3.fmu`` (skipped when its inputs are unchanged); with
    ``arrays`` False the scalar variant ``NeuromuscularController_fmi3_scalar.fmu``."""
    build_dir = Path(build_dir).resolve()
    name = FMU3_NAME if arrays else FMU3_SCALAR_NAME
    fmu_path = build_dir / name
    stamp = build_dir / (name + ".sha256")
    with _locked(build_dir / ".fmu_build.lock"):
        digest = inputs_hash()
        # the first word: an FMU built with more platforms from the same inputs is current too
        if not force and fmu_path.exists() and stamp.exists() and stamp.read_text().split()[:1] == [digest]:
            return fmu_path
        work = build_dir / ("fmu3" if arrays else "fmu3_scalar")
        generated = write_generated_fmi3(work / "generated", arrays)
        cmake = str(cmake_executable())
        cbuild = work / "cmake"
        _run([cmake, "-S", str(CONTROLLER_DIR), "-B", str(cbuild), "-DCMAKE_BUILD_TYPE=Release", "-DRW_FMI3=ON",
              f"-DRW_GENERATED_DIR={work / 'generated'}", f"-DRW_FMI2_HEADERS_DIR={fmi2_headers_dir()}"],
             "CMake configure (FMI 3)")
        _run([cmake, "--build", str(cbuild), "--target", "NeuromuscularController_fmi3", "-j", "2"],
             "CMake build (FMI 3)")
        binary = cbuild / "fmi3" / f"{MODEL_IDENTIFIER}.so"
        if not binary.exists():
            raise FmuBuildError(f"CMake build produced no {binary}")
        partial = build_dir / (name + f".partial-{os.getpid()}")
        _package(partial, generated, {PLATFORM_TUPLE: binary})
        os.replace(partial, fmu_path)
        stamp.write_text(digest + "\n")
        return fmu_path


def build_fmu3_platforms(build_dir: Path = Path("build"), platforms: Sequence[Platform] | None = None,
                         force: bool = False) -> Path:
    """The FMI 3 twin with a binary per desktop platform, cross-compiled as platforms.py does for FMI 2."""
    from .platforms import PLATFORMS, compile_library, platforms_stamp

    chosen = PLATFORMS if platforms is None else tuple(platforms)
    build_dir = Path(build_dir).resolve()
    fmu_path = build_dir / FMU3_NAME
    stamp = build_dir / (FMU3_NAME + ".sha256")
    with _locked(build_dir / ".fmu_build.lock"):
        digest = platforms_stamp(chosen)
        if not force and fmu_path.exists() and stamp.exists() and stamp.read_text().strip() == digest:
            return fmu_path
        generated = write_generated_fmi3(build_dir / "fmu3" / "generated")
        directory = generated["table3"].parent
        binaries = {p.fmi3_name: compile_library(p, directory, build_dir / "fmu3" / "platforms" / p.fmi3_name
                                                 / p.library_name, FMU3_C_SOURCES) for p in chosen}
        partial = build_dir / (FMU3_NAME + f".partial-{os.getpid()}")
        _package(partial, generated, binaries)
        os.replace(partial, fmu_path)
        stamp.write_text(digest + "\n")
        return fmu_path
