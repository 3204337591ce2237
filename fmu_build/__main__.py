"""``python -m reflexwalk.fmu_build [build_dir] [--force] [--docs]``: build the FMU and print its path;
with ``--docs``, regenerate docs/fmu_variables.md (the variable table) instead; with ``--fmi3-scalar``, also
build the FMI 3 twin's scalar variant (every CPG shape knot a scalar, for OMSimulator)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..resources import project_dir
from .build import build_fmu
from .generate import documentation_markdown

DOCS_TABLE = project_dir() / "docs" / "fmu_variables.md"  # the checkout's docs


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m reflexwalk.fmu_build", description=__doc__)
    parser.add_argument("build_dir", nargs="?", type=Path, default=Path("build"))
    parser.add_argument("--force", action="store_true", help="rebuild even if nothing changed")
    parser.add_argument("--docs", action="store_true", help="write docs/fmu_variables.md and exit")
    parser.add_argument("--fmi3-scalar", action="store_true",
                        help="also build NeuromuscularController_fmi3_scalar.fmu (FMI 3 without array variables)")
    args = parser.parse_args(argv)
    if args.docs:
        DOCS_TABLE.write_text(documentation_markdown(), encoding="utf-8")
        print(DOCS_TABLE)
        return 0
    print(build_fmu(args.build_dir, force=args.force))
    if args.fmi3_scalar:
        from .fmi3 import build_fmu3  # noqa: PLC0415 - only this option needs the FMI 3 build

        print(build_fmu3(args.build_dir, force=args.force, arrays=False))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
