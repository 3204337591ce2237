"""``python -m reflexwalk.fmu_build [build_dir] [--force] [--docs]``: build the FMU and print its path;
with ``--docs``, regenerate docs/fmu_variables.md (the variable table) instead."""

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
    args = parser.parse_args(argv)
    if args.docs:
        DOCS_TABLE.write_text(documentation_markdown(), encoding="utf-8")
        print(DOCS_TABLE)
        return 0
    print(build_fmu(args.build_dir, force=args.force))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
