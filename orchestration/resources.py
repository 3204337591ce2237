"""Where the toolkit's own files are: scenarios, parameter sets, the controller's C sources and its FMU.

The one place that knows the two layouts (docs: README "pip install"):

- **source checkout** (a clone, its editable install, an unpacked sdist): the package is the project's
  `orchestration/` folder; scenarios, parameter sets and C sources are read from the project's `scenarios/`,
  `params/` and `controller_c/`, and the FMU is built on demand into `<project>/build/` (as `make walk` does).
- **installed wheel**: the package carries the same files in `reflexwalk/data/` (mapped from those folders
  when the wheel is built, see pyproject.toml) and the FMU compiled when the wheel was built in
  `reflexwalk/data/fmu/`. Nothing is ever written there: an FMU compiled on the user's machine
  (`reflexwalk build --force`) goes to the user cache folder, `$XDG_CACHE_HOME/reflexwalk/<version>/`
  (default `~/.cache/reflexwalk/<version>/`), and is used instead of the shipped one from then on.

This module imports nothing beyond the standard library and `errors`, so the wheel build hook (setup.py) can
use it from the source tree before any dependency is installed.
"""

from __future__ import annotations

import importlib.resources
import os
from pathlib import Path

from .errors import UserError

FMU_NAME = "NeuromuscularController.fmu"


def _package_dir() -> Path:
    # installed from a wheel or a checkout, the package is always a folder on disk (never a zip)
    return Path(str(importlib.resources.files("reflexwalk")))


def data_dir() -> Path | None:
    """`reflexwalk/data/` of an installed wheel, or None in a source checkout."""
    folder = _package_dir() / "data"
    return folder if (folder / "scenarios").is_dir() else None


def checkout_root() -> Path | None:
    """The project folder of a source checkout (holds pyproject.toml and controller_c/), else None."""
    if data_dir() is not None:
        return None
    root = _package_dir().parent
    if (root / "pyproject.toml").is_file() and (root / "controller_c").is_dir() and (root / "scenarios").is_dir():
        return root
    return None


def _base() -> Path:
    folder = data_dir() or checkout_root()
    if folder is None:
        raise UserError(f"{_package_dir()}: reflexwalk is installed without its data (no data/ folder and not a "
                        "source checkout); reinstall it from a wheel or a clone")
    return folder


def scenarios_dir() -> Path:
    """The shipped scenario files (`scenarios/*.toml`)."""
    return _base() / "scenarios"


def params_dir() -> Path:
    """The shipped controller parameter sets (`params/*.toml`)."""
    return _base() / "params"


def controller_dir() -> Path:
    """The controller's C sources with their CMakeLists.txt (`controller_c/`)."""
    return _base() / "controller_c"


def norms_dir() -> Path:
    """The human gait norms (`gait/norm_data/`, package data in both layouts)."""
    return _package_dir() / "gait" / "norm_data"


def user_cache_dir() -> Path:
    """Where an installed reflexwalk compiles its FMU: `$XDG_CACHE_HOME/reflexwalk/<version>` (~/.cache)."""
    from . import __version__

    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "reflexwalk" / __version__


def shipped_fmu() -> Path | None:
    """The FMU compiled when the wheel was built, or None (source checkout, or a wheel without one)."""
    data = data_dir()
    if data is None or not (data / "fmu" / FMU_NAME).is_file():
        return None
    return data / "fmu" / FMU_NAME


def fmu_build_dir() -> Path:
    """Where `reflexwalk build` compiles: `<project>/build` in a checkout, else the user cache folder."""
    root = checkout_root()
    return root / "build" if root is not None else user_cache_dir()


def default_fmu_path() -> Path:
    """The controller FMU every run uses.

    Checkout: build `<project>/build/NeuromuscularController.fmu` if its sources changed (a cheap no-op
    otherwise). Installed: the one compiled into the user cache by `reflexwalk build --force` if there is
    one (kept up to date), else the shipped one; a wheel without an FMU compiles into the cache.
    """
    from reflexwalk.fmu_build import build_fmu

    build_dir = fmu_build_dir()
    shipped = shipped_fmu()
    if checkout_root() is None and shipped is not None and not (build_dir / FMU_NAME).exists():
        return shipped
    return build_fmu(build_dir)


def shipped_names(folder: Path) -> list[str]:
    """NAME of every `folder`/NAME.toml, and FAMILY/NAME of the families in its subfolders (fbl_paper/sol01)."""
    families = [f"{p.parent.name}/{p.stem}" for p in folder.glob("*/*.toml")]
    return sorted([p.stem for p in folder.glob("*.toml")] + families)


def shipped_file(folder: Path, text: str | Path) -> Path | None:
    """The shipped file that a name names: `folder`/NAME.toml for a bare name ("walk_slopes", "gh2010.toml"),
    `folder`/FAMILY/NAME.toml for "fbl_paper/sol01"; None for any other path or no such file."""
    path = Path(text)
    name = path.name[:-5] if path.name.endswith(".toml") else path.name
    if len(path.parts) not in (1, 2) or ".." in path.parts or path.is_absolute():
        return None
    candidate = folder / path.parent / f"{name}.toml"
    return candidate if candidate.is_file() else None


def _resolve(text: str | Path, folder: Path, what: str, shipped: str) -> Path:
    if "\0" in str(text):
        raise UserError(f"{text!r}: a {what} path cannot contain a NUL character")
    path = Path(text)
    if path.is_file():
        return path
    found = shipped_file(folder, path)
    if found is not None:
        return found
    raise UserError(f"{text}: {what} not found, nor a shipped {shipped} of that name; shipped {shipped}s: "
                    f"{', '.join(shipped_names(folder))} (`reflexwalk init DIR` copies them for editing)")


def resolve_scenario(text: str | Path) -> Path:
    """A scenario given on the command line: a path if that file exists, else a shipped name (`walk_slopes`)."""
    return _resolve(text, scenarios_dir(), "scenario file", "scenario")


#: Parameter sets that were shipped in params/ and left it: NAME -> where the file went (in the source repository)
#: and what it is there. `--params NAME` (or `params/NAME.toml`, a scenario's `params = "NAME"`) says so in one
#: line instead of "not found".
MOVED_PARAMS: dict[str, tuple[str, str]] = {
    f"fbl_opt_seed{n}": (f"studies/optimize/quick_fbl/fbl_opt_seed{n}.toml",
                         "the small-budget history: 3 terrains x 15 s, 8 particles x 20 generations")
    for n in (1, 2, 3, 4)
}
#: What replaces them: the optimized FBL family by the paper's procedure (issue 27).
OPTIMIZED_FBL = "fbl_paper/sol01"
OPTIMIZED_FBL_README = "params/fbl_paper/README.md"


def moved_params(text: str | Path) -> str | None:
    """The one-line note for a parameter set that left params/ (MOVED_PARAMS), named bare ("fbl_opt_seed1",
    "fbl_opt_seed1.toml") or as params/NAME.toml; None for any other name."""
    path = Path(text)
    name = path.name[:-5] if path.name.endswith(".toml") else path.name
    if name not in MOVED_PARAMS or (len(path.parts) > 1 and path.parent.name != "params"):
        return None
    where, what = MOVED_PARAMS[name]
    return (f"{text}: moved to {where} ({what}); the optimized FBL family is {OPTIMIZED_FBL} ... "
            f"({OPTIMIZED_FBL_README}): use --params {OPTIMIZED_FBL}, or give the moved file's path in a checkout")


def resolve_params(text: str | Path) -> Path:
    """A `--params` value: a path if that file exists, else a shipped parameter set (`fbl_paper/sol01`, `gh2010`);
    a set that left params/ (MOVED_PARAMS) gets a note saying where it went."""
    try:
        return _resolve(text, params_dir(), "parameter file", "parameter set")
    except UserError:
        note = moved_params(text)
        if note is None:
            raise
        raise UserError(note) from None


def project_dir() -> Path:
    """Where the developer tools (`cpg models`, `cpg fdbmin`, goldens) read and write the project's own files:
    the checkout, else the current folder (never the installed package)."""
    return checkout_root() or Path.cwd()
