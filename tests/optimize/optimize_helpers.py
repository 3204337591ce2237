"""Helpers for the optimization tests: tiny CONFIG files with the synthetic evaluator."""

from __future__ import annotations

from pathlib import Path
from typing import Any

SYNTHETIC = "reflexwalk.optimize.synthetic:evaluate"


def write_config(folder: Path, *, name: str = "config.toml", options: str = "", extra: str = "",
                 **top: Any) -> Path:
    """A 3-parameter CONFIG with the synthetic evaluator; keyword arguments override top-level keys."""
    (folder / "start.toml").write_text("[p]\na = 0.5\nb = 0.5\nc = 0.2\nfixed = 7.0\n", encoding="utf-8")
    values = {"algorithm": "pso", "population": 4, "generations": 3, "seed": 3, "start": "start.toml",
              "duration_s": 20.0, "terrains": 2, "timeout_s": 30.0, **top}

    def toml(value: Any) -> str:
        if isinstance(value, str):
            return f'"{value}"'
        return str(value).lower() if isinstance(value, bool) else repr(value)

    lines = [f"{key} = {toml(value)}" for key, value in values.items()]
    text = "\n".join(lines) + f"\n{extra}\n[evaluator]\nfunction = \"{SYNTHETIC}\"\n"
    if options:
        text += f"options = {{ {options} }}\n"
    text += '[parameters]\n"p.a" = [0.0, 1.0]\n"p.b" = [0.0, 1.0]\n"p.c" = [0.0, 2.0]\n'
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path
