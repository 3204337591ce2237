"""Build backend of reflexwalk: setuptools, plus the controller FMU compiled into every wheel.

pyproject.toml names this module (`build-backend`, `backend-path = ["."]`) and its two commands
(`[tool.setuptools.cmdclass]`):

- `BuildPy`: after the Python files and package data are in place, compile the controller FMU from the C
  sources of the tree being built (reflexwalk.fmu_build, i.e. CMake and the system C compiler) and put it at
  `reflexwalk/data/fmu/NeuromuscularController.fmu`, so an installed wheel needs no compiler. Editable
  installs (`make test`, `pip install -e .`) skip this: a checkout builds its own FMU into build/ on demand.
- `BdistWheel`: tag the wheel `py3-none-<platform>`: the Python code is pure, the FMU's binary is not. The
  platform tag is computed from the binary inside the FMU (reflexwalk.fmu_build.wheel_tag: the newest glibc
  symbol version it imports), so it follows whatever toolchain built that binary.

A wheel build also needs fmpy (the FMI 2.0 headers) and cmake; they are asked for by
`get_requires_for_build_wheel` only, so editable installs and sdists do not download them.
"""

from __future__ import annotations

import importlib.util
import shutil
import sys
import tempfile
from pathlib import Path
from types import ModuleType

from setuptools import build_meta as _setuptools
from setuptools.build_meta import *  # noqa: F403  (the rest of the PEP 517 hooks, unchanged)
from setuptools.command.bdist_wheel import bdist_wheel
from setuptools.command.build_py import build_py

TREE = Path(__file__).resolve().parent
FMU_IN_WHEEL = Path("reflexwalk") / "data" / "fmu" / "NeuromuscularController.fmu"
WHEEL_BUILD_REQUIRES = ["fmpy>=0.3.32", "cmake>=3.25"]


def get_requires_for_build_wheel(config_settings: dict | None = None) -> list[str]:
    return _setuptools.get_requires_for_build_wheel(config_settings) + WHEEL_BUILD_REQUIRES


def _load(name: str, folder: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, folder / "__init__.py",
                                                  submodule_search_locations=[str(folder)])
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def source_fmu_build() -> ModuleType:
    """`reflexwalk.fmu_build` of the tree being built (not any installed reflexwalk, e.g. an editable one)."""
    for name in [n for n in sys.modules if n == "reflexwalk" or n.startswith("reflexwalk.")]:
        del sys.modules[name]
    _load("reflexwalk", TREE / "orchestration")
    fmu_build = _load("reflexwalk.fmu_build", TREE / "fmu_build")
    from reflexwalk.fmu_build import build, wheel_tag  # noqa: F401  (submodules of this tree, loaded now)

    if not build.CONTROLLER_DIR.resolve().is_relative_to(TREE):
        raise RuntimeError(f"the FMU would be built from {build.CONTROLLER_DIR}, outside the tree {TREE}")
    return fmu_build


class BuildPy(build_py):
    """build_py, then the controller FMU into build_lib/reflexwalk/data/fmu/ and the compiled exchange step
    (reflexwalk.native) into build_lib/reflexwalk/native/."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        fmu_build = source_fmu_build()
        target = Path(self.build_lib) / FMU_IN_WHEEL
        target.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(prefix="reflexwalk-wheel-fmu-") as work:
            shutil.copyfile(fmu_build.build_fmu(Path(work), force=True), target)
        print(f"reflexwalk: compiled the controller FMU into {target}")
        # the compiled exchange step beside its sources (reflexwalk/native/), so that walking needs no compiler
        from reflexwalk.native import library

        native = library.compile_library(Path(self.build_lib) / "reflexwalk" / "native")
        print(f"reflexwalk: compiled the exchange step into {native}")


class BdistWheel(bdist_wheel):
    """A `py3-none-manylinux_X_Y_<arch>` wheel: pure Python plus the FMU binary it carries as package data
    (no Python extension module, so the files stay in purelib)."""

    def get_tag(self) -> tuple[str, str, str]:
        if "editable_wheel" in self.distribution.commands:  # an editable install carries no FMU: pure
            return super().get_tag()
        fmu = Path(self.get_finalized_command("build_py").build_lib) / FMU_IN_WHEEL
        if not fmu.is_file():
            raise RuntimeError(f"{fmu}: no FMU was built; the wheel cannot be tagged")
        return "py3", "none", source_fmu_build().wheel_tag.wheel_platform_tag(fmu)
