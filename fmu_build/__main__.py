"""``python -m reflexwalk.fmu_build [build_dir] [--force]``: build the FMU and print its path."""

from __future__ import annotations

import argparse
from pathlib import Path

from .build import build_fmu


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m reflexwalk.fmu_build", description=__doc__)
    parser.add_argument("build_dir", nargs="?", type=Path, default=Path("build"))
    parser.add_argument("--force", action="store_true", help="rebuild even if nothing changed")
    args = parser.parse_args(argv)
    print(build_fmu(args.build_dir, force=args.force))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
