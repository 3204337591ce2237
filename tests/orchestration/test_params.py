"""Parameter files: dotted TOML tables <-> FMU names, checked against the FMU's own declarations."""

from pathlib import Path

import pytest

from reflexwalk.errors import ParamsError
from reflexwalk.fmu_interface import FmuInterface, Variable
from reflexwalk.params import check_params, flatten, load_params, nest, write_params


def _interface() -> FmuInterface:
    def par(name: str, kind: str, lo: float | None, hi: float | None) -> Variable:
        return Variable(name, 1, kind, "parameter", None, lo, hi, "1", "")

    variables = {
        "reflex.G_SOL": par("reflex.G_SOL", "Real", 0.0, 10.0),
        "muscle.substeps": par("muscle.substeps", "Integer", 1.0, 100.0),
        "choice.trunk_balance_rectified": par("choice.trunk_balance_rectified", "Boolean", None, None),
    }
    return FmuInterface(Path("x.fmu"), "guid", "M", "2.0", variables)


def test_flatten_and_nest_are_inverse() -> None:
    nested = {"reflex": {"G_SOL": 1.2, "k_p": 1.91}, "basal": {"stance": {"VAS": 0.09}}}
    flat = flatten(nested)
    assert flat == {"reflex.G_SOL": 1.2, "reflex.k_p": 1.91, "basal.stance.VAS": 0.09}
    assert nest(flat) == nested


def test_write_then_load_roundtrip(tmp_path: Path) -> None:
    values = {"reflex.G_SOL": 1.2345678901234567, "muscle.substeps": 20, "choice.trunk_balance_rectified": True}
    path = tmp_path / "p.toml"
    write_params(path, values, header="made by a test\nsecond line")
    assert path.read_text().startswith("# made by a test\n# second line\n")
    assert load_params(path) == values  # floats round-trip exactly through TOML
    assert not list(tmp_path.glob(".p.toml.*")), "no temp file left behind"


def test_check_accepts_valid_values() -> None:
    checked = check_params({"reflex.G_SOL": 2, "muscle.substeps": 10}, _interface(), "f.toml")
    assert checked == {"reflex.G_SOL": 2.0, "muscle.substeps": 10}
    assert isinstance(checked["reflex.G_SOL"], float)


@pytest.mark.parametrize(
    ("values", "fragment"),
    [
        ({"reflex.G_SOLL": 1.0}, "'reflex.G_SOLL' is not a parameter"),
        ({"G_SOL": 1.0}, "did you mean 'reflex.G_SOL'"),
        ({"reflex.G_SOL": 11.0}, "allowed range is [0, 10]"),
        ({"reflex.G_SOL": "high"}, "expected a number"),
        ({"reflex.G_SOL": float("nan")}, "expected a finite number"),
        ({"muscle.substeps": 2.5}, "expected an integer"),
        ({"choice.trunk_balance_rectified": 1}, "expected true or false"),
    ],
)
def test_check_refuses_bad_values(values: dict, fragment: str) -> None:
    with pytest.raises(ParamsError) as info:
        check_params(values, _interface(), "my.toml")
    assert str(info.value).startswith("my.toml: ")
    assert fragment in str(info.value)


def test_load_reports_missing_and_malformed_files(tmp_path: Path) -> None:
    with pytest.raises(ParamsError, match="not found"):
        load_params(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[reflex\nG_SOL = 1\n")
    with pytest.raises(ParamsError, match="bad.toml: not valid TOML"):
        load_params(bad)
