"""`reflexwalk export`: what it writes, and the one-line refusals (exit 2) of what it cannot export."""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest

from reflexwalk.cli import main


def test_export_body_writes_the_fmu_and_prints_its_path(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "body.fmu"
    assert main(["export", "body", "walk_slopes", "--seed", "3", "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    with zipfile.ZipFile(out) as z:
        assert '"seed": 3' in z.read("resources/body_config.json").decode()


@pytest.mark.parametrize("kind", ["body", "ssp", "fmu"])
def test_a_supraspinal_schedule_is_refused_in_one_line(kind: str, tmp_path: Path,
                                                       capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "walker.out"
    assert main(["export", kind, "speed_transition", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "[[supraspinal]]" in err, err
    assert err.startswith("reflexwalk export: error: ")
    assert not out.exists()


def test_an_out_folder_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["export", "ssp", "walk_flat", "--out", str(tmp_path)]) == 2
    assert "is a folder" in capsys.readouterr().err


def test_export_ssp_warns_of_the_enumeration_parameters_libcosim_drops(tmp_path: Path,
                                                                        capsys: pytest.CaptureFixture) -> None:
    """libcosim ignores FMI Enumeration variables, so a 3FBL parameter set's pathway types would silently be the
    defaults there: one warning line names them (the SSP itself carries them)."""
    out = tmp_path / "walker.ssp"
    assert main(["export", "ssp", "walk_flat", "--params", "3fbl_hipB", "--out", str(out)]) == 0
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "cpg.HAM_from_HAM_force.type" in err and "libcosim" in err, err
    with zipfile.ZipFile(out) as z:
        assert 'name="cpg.HAM_from_HAM_force.type"' in z.read("resources/walk_flat.ssv").decode()
