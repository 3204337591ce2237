"""Controller FMU tooling: variable table -> modelDescription.xml + C sources, CMake build, packaging.

Public API: ``build_fmu(build_dir, force) -> Path`` (see build.py).
"""

from .build import FmuBuildError, build_fmu, cmake_build_dir

__all__ = ["FmuBuildError", "build_fmu", "cmake_build_dir"]
