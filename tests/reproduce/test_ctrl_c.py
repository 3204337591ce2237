"""Ctrl-C during `reflexwalk reproduce` (issue 29, "Interrupts"): one line, no traceback, what was kept and the
command that continues (`all`: --resume keeps the finished results; a heavy result: its walked cells)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from reflexwalk.cli import main as cli_main
from reflexwalk.reproduce import cli
from reflexwalk.reproduce.core import Outcome
from reflexwalk.reproduce.registry import BY_NAME, RESULTS
from reflexwalk.reproduce.report import Done


def test_a_stopped_all_says_how_many_results_it_kept_and_how_to_continue(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    calls: list[str] = []

    def reproduce(name: str, out: Path, **_: Any) -> Done:
        calls.append(name)
        if len(calls) == 2:
            raise KeyboardInterrupt("SIGINT")
        return Done(BY_NAME[name], Outcome([]), "quick", "now", "abc", 0.0)

    monkeypatch.setattr(cli, "reproduce", reproduce)
    out = tmp_path / "r"
    assert cli_main(["reproduce", "all", "--quick", "--out", str(out)]) == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err == (f"reflexwalk reproduce: stopped by SIGINT after 1/{len(RESULTS)} results, kept in {out}; "
                   f"continue with: reflexwalk reproduce all --quick --out {out} --resume\n")
    assert not (out / "reproduction.md").exists()


def _interrupt(argv: list[str], cwd: Path, after_s: float) -> tuple[int, str]:
    """Run `python -m reflexwalk.cli ARGV`, send SIGINT to its whole process group (as a terminal does) after
    `after_s`; its exit status and stderr."""
    proc = subprocess.Popen([sys.executable, "-m", "reflexwalk.cli", *argv], cwd=cwd, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(after_s)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, err


def test_ctrl_c_stops_reproduce_all_quick_with_one_line(tmp_path: Path) -> None:
    """The real thing, during the first results' walks (about 7 s)."""
    code, err = _interrupt(["reproduce", "all", "--quick", "--out", str(tmp_path / "r")], tmp_path, 6)
    assert code == 130, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith("reflexwalk reproduce: stopped by SIGINT after ")
    assert (f"; continue with: reflexwalk reproduce all --quick --out {tmp_path / 'r'} --resume" in err
            or f"; start again with: reflexwalk reproduce all --quick --out {tmp_path / 'r'}" in err)


@pytest.mark.slow  # a Dask cluster of 2 workers and the first cells of the full Table 4 sweep: about 20 s
def test_ctrl_c_stops_a_heavy_result_on_the_dask_pool_with_one_line(tmp_path: Path) -> None:
    out = tmp_path / "t4"
    code, err = _interrupt(["reproduce", "table4", "--workers", "2", "--out", str(out)], tmp_path, 18)
    assert code == 130, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith("reflexwalk reproduce: stopped by SIGINT; ")
    assert f"reflexwalk reproduce table4 --workers 2 --out {out}" in err
