"""`reflexwalk optimize --scheduler ADDRESS` against a real `dask scheduler` and `dask worker` started here on
127.0.0.1 (port chosen by the OS), always torn down."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from optimize_helpers import write_config

from reflexwalk.optimize.cli import main

DASK = Path(sys.executable).with_name("dask")
STARTUP_S = 60.0  # generous: both processes import distributed on a loaded 2-core machine


def _stop(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=15)


@pytest.fixture
def scheduler_address(tmp_path: Path) -> Iterator[str]:
    scheduler_file = tmp_path / "scheduler.json"
    log = (tmp_path / "dask.log").open("w")
    processes = []
    try:
        processes.append(subprocess.Popen(
            [str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
             "--scheduler-file", str(scheduler_file)], cwd=tmp_path, stdout=log, stderr=subprocess.STDOUT))
        deadline = time.monotonic() + STARTUP_S
        while not scheduler_file.exists():
            assert time.monotonic() < deadline and processes[0].poll() is None, "dask scheduler did not start"
            time.sleep(0.1)
        time.sleep(0.2)  # the file is written in one go, but give it a moment to be complete
        address = json.loads(scheduler_file.read_text())["address"]
        processes.append(subprocess.Popen(
            [str(DASK), "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard",
             "--host", "127.0.0.1", "--local-directory", str(tmp_path / "worker-space")],
            cwd=tmp_path, stdout=log, stderr=subprocess.STDOUT))
        yield address
    finally:
        for process in reversed(processes):
            _stop(process)
        log.close()


def test_cli_runs_on_an_external_cluster(tmp_path: Path, scheduler_address: str,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    config = write_config(tmp_path, population=4, generations=2, terrains=2)
    assert scheduler_address.startswith("tcp://127.0.0.1:")
    assert main([str(config), "--out", str(tmp_path / "run"), "--scheduler", scheduler_address]) == 0
    out = capsys.readouterr().out
    assert "generation 1/2: best stage" in out and "generation 2/2: best stage" in out
    records = [json.loads(line) for line in (tmp_path / "run" / "history.jsonl").read_text().splitlines()]
    assert len(records) == 8
    workers = {t["worker"] for r in records for t in r["terrains"]}
    assert len(workers) == 1 and workers.pop().startswith("tcp://127.0.0.1:")  # the one external worker
    assert all(t["error"] is None for r in records for t in r["terrains"])
