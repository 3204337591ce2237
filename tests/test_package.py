"""The package installs with its three layers importable under one name."""

import importlib


def test_layers_importable() -> None:
    for name in ("reflexwalk", "reflexwalk.mechanics", "reflexwalk.fmu_build"):
        assert importlib.import_module(name).__name__ == name
