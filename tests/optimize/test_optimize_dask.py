"""Optimizations with the synthetic evaluator on an embedded 2-worker LocalCluster: outputs, resume,
failed evaluations (exception, timeout, worker death)."""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from optimize_helpers import write_config

from reflexwalk.optimize.config import OptimizeConfigError, load_config
from reflexwalk.optimize.run import GenerationReport, Optimization, optimize

# What must be identical between two runs of the same config (wall times and worker names may differ).
DETERMINED = ("generation", "index", "unit_point", "parameters", "stage", "value", "loss", "terrain_seeds")


def history(folder: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in (folder / "history.jsonl").read_text().splitlines()]


def determined(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [{k: r[k] for k in DETERMINED} | {"summaries": [t["summary"] for t in r["terrains"]]} for r in records]


def test_tiny_optimization_writes_history_best_params_and_plot(tmp_path: Path, local_client: Any) -> None:
    config = load_config(write_config(tmp_path, population=4, generations=3, terrains=2))
    reports: list[GenerationReport] = []
    result = optimize(config, tmp_path / "run", client=local_client, on_generation=reports.append)

    records = history(tmp_path / "run")
    assert len(records) == 4 * 3
    assert [r["generation"] for r in records] == [g for g in (1, 2, 3) for _ in range(4)]
    for record in records:
        assert len(record["terrain_seeds"]) == 2 and len(record["terrains"]) == 2
        assert record["stage"] == min(t["stage"] for t in record["terrains"])  # the worst terrain counts
        assert record["wall_time_s"] > 0 and all(t["error"] is None for t in record["terrains"])
        assert set(record["parameters"]) == {"p.a", "p.b", "p.c"}
        assert 0.0 <= record["parameters"]["p.c"] <= 2.0

    best = max(records, key=lambda r: (r["stage"], r["value"]))
    assert (result.best.stage, result.best.value) == (best["stage"], best["value"])
    written = tomllib.loads((tmp_path / "run" / "best.toml").read_text())
    assert written["p"]["a"] == best["parameters"]["p.a"] and written["p"]["fixed"] == 7.0  # base kept
    assert (tmp_path / "run" / "convergence.png").stat().st_size > 10_000

    assert [r.generation for r in reports] == [1, 2, 3]
    assert all(r.evaluations_per_s > 0 and r.failed == 0 for r in reports)
    assert reports[-1].best == result.best
    assert "generation 3/3: best stage" in reports[-1].line()
    checkpoint = json.loads((tmp_path / "run" / "checkpoint.json").read_text())
    assert checkpoint["generations_done"] == 3


@pytest.mark.parametrize("algorithm", ["pso", "cmaes"])
def test_resume_continues_as_if_uninterrupted(tmp_path: Path, local_client: Any, algorithm: str) -> None:
    config = load_config(write_config(tmp_path, algorithm=algorithm, population=4, generations=4, terrains=2))
    optimize(config, tmp_path / "straight", client=local_client)

    def stop_after_two(report: GenerationReport) -> None:
        if report.generation == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        optimize(config, tmp_path / "interrupted", client=local_client, on_generation=stop_after_two)
    # A kill in the middle of writing generation 3 leaves a partial line behind the checkpoint.
    with (tmp_path / "interrupted" / "history.jsonl").open("a") as fh:
        fh.write('{"generation": 2, "index": 0, "unit_po')
    assert len((tmp_path / "interrupted" / "history.jsonl").read_text().splitlines()) == 2 * 4 + 1

    resumed = optimize(config, tmp_path / "interrupted", client=local_client, resume=True)
    assert resumed.generations_done == 4
    assert determined(history(tmp_path / "interrupted")) == determined(history(tmp_path / "straight"))
    assert (tmp_path / "interrupted" / "best.toml").read_text() == (tmp_path / "straight" / "best.toml").read_text()


def test_resume_refuses_a_changed_config_and_allows_more_generations(tmp_path: Path, local_client: Any) -> None:
    config = load_config(write_config(tmp_path, population=4, generations=1, terrains=1))
    optimize(config, tmp_path / "run", client=local_client)
    with pytest.raises(OptimizeConfigError, match="different configuration"):
        Optimization(load_config(write_config(tmp_path, name="other.toml", population=4, generations=1,
                                              terrains=1, seed=99)), tmp_path / "run").run(local_client, True)
    with pytest.raises(OptimizeConfigError, match="already holds an optimization run"):
        optimize(config, tmp_path / "run", client=local_client)
    longer = load_config(write_config(tmp_path, name="longer.toml", population=4, generations=2, terrains=1))
    assert optimize(longer, tmp_path / "run", client=local_client, resume=True).generations_done == 2
    optimize(longer, tmp_path / "straight", client=local_client)
    assert len(history(tmp_path / "run")) == 8
    assert determined(history(tmp_path / "run")) == determined(history(tmp_path / "straight"))


def failures_of(record: dict[str, Any]) -> list[str]:
    return [t["error"] for t in record["terrains"] if t["error"] is not None]


def test_evaluator_exception_is_a_failed_evaluation(tmp_path: Path, local_client: Any,
                                                    caplog: pytest.LogCaptureFixture) -> None:
    # The synthetic evaluator raises for u0 in [0, 0.5]: the start point (u0 = 0.5) always fails.
    config = load_config(write_config(tmp_path, population=4, generations=2, terrains=2,
                                      options="raise_when_u0_in = [0.0, 0.5]"))
    result = optimize(config, tmp_path / "run", client=local_client)
    records = history(tmp_path / "run")
    failed = [r for r in records if r["unit_point"][0] <= 0.5]
    assert failed and records[0] in failed
    for record in failed:
        assert record["stage"] == 0 and record["value"] is None  # -inf is written as null
        assert all("RuntimeError: synthetic failure" in e for e in failures_of(record))
    assert all(r["stage"] >= 1 for r in records if r["unit_point"][0] > 0.5)
    assert result.best.stage >= 1 and math.isfinite(result.best.value)
    assert "failed evaluation: RuntimeError" in caplog.text


def test_timeout_and_worker_death_are_failed_evaluations(tmp_path: Path, local_client: Any) -> None:
    # One candidate hangs (u0 = 0.5 exactly: the start point), particles with u0 in [0.3, 0.4] kill
    # their worker process. With allowed-failures = 0 (the session cluster) a death is final at once.
    config = load_config(write_config(tmp_path, population=4, generations=1, terrains=1, timeout_s=2.0,
                                      options="hang_when_u0_in = [0.5, 0.5], crash_when_u0_in = [0.3, 0.4]"))
    points = Optimization(config, tmp_path / "probe").optimizer.ask()
    assert points[0, 0] == 0.5 and np.any((0.3 <= points[:, 0]) & (points[:, 0] <= 0.4))

    optimize(config, tmp_path / "run", client=local_client)
    records = history(tmp_path / "run")
    assert failures_of(records[0]) == ["timed out after 2 s"] and records[0]["stage"] == 0
    for record in records[1:]:
        if 0.3 <= record["unit_point"][0] <= 0.4:
            assert record["stage"] == 0 and "KilledWorker" in failures_of(record)[0]
        else:
            assert record["stage"] >= 1 and not failures_of(record)
    # The cluster is usable afterwards: the restarted/replaced workers come back.
    assert local_client.submit(sum, [1, 2], pure=False).result(timeout=30) == 3


def test_kill_on_the_command_line_then_resume(tmp_path: Path, local_client: Any) -> None:
    """A real `kill` (SIGTERM; Ctrl-C takes the same path, KeyboardInterrupt) to `python -m
    reflexwalk.optimize.cli`: exit 130 after a complete generation; resuming gives the same history as a run
    that was never interrupted."""
    path = write_config(tmp_path, population=4, generations=4, terrains=1, options="work_iterations = 50_000")
    run_dir = tmp_path / "run"
    # The command connects to the session's cluster (starting its own would cost seconds, not add coverage).
    process = subprocess.Popen([sys.executable, "-m", "reflexwalk.optimize.cli", str(path), "--out", str(run_dir),
                                "--scheduler", local_client.scheduler.address],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60.0  # start-up on a loaded machine
        while not _generations_done(run_dir) >= 1:
            assert process.poll() is None and time.monotonic() < deadline, process.communicate()
            time.sleep(0.05)
        process.send_signal(signal.SIGTERM)
        _, err = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    assert process.returncode == 130, err
    assert "interrupted; continue with --resume" in err and "Traceback" not in err
    interrupted_at = _generations_done(run_dir)
    assert 1 <= interrupted_at < 4

    config = load_config(path)
    optimize(config, run_dir, client=local_client, resume=True)
    optimize(config, tmp_path / "straight", client=local_client)
    assert determined(history(run_dir)) == determined(history(tmp_path / "straight"))


def _generations_done(run_dir: Path) -> int:
    try:
        return json.loads((run_dir / "checkpoint.json").read_text())["generations_done"]
    except (FileNotFoundError, json.JSONDecodeError):
        return 0


def test_a_studys_convergence_plot_is_redrawn_from_its_history(tmp_path: Path, capsys, monkeypatch):
    """`python -m reflexwalk.optimize.figures.convergence_plot CONFIG HISTORY`: an evaluator objective's run is
    drawn with its own stage names (the study's history is all that is kept of a run folder)."""
    from reflexwalk.optimize.figures import convergence_plot

    seen: dict[str, object] = {}
    real = convergence_plot.plot_convergence

    def spy(path, scores, population, title, names=convergence_plot.STAGE_NAMES):
        seen.update(names=tuple(names), n=len(scores))
        real(path, scores, population, title, names)

    history = tmp_path / "history.jsonl"
    history.write_text("".join(json.dumps({"generation": g, "stage": s, "value": v}) + "\n"
                               for g, s, v in ((1, 1, 3.5), (1, 2, 0.4), (2, 2, None), (2, 2, 0.6))))
    config = Path(__file__).resolve().parents[2] / "studies" / "cpg_speed_sweep" / "modulability.toml"
    monkeypatch.setattr(convergence_plot, "plot_convergence", spy)
    assert convergence_plot.main([str(config), str(history)]) == 0
    assert seen == {"names": ("failed", "walks", "span", "smooth", "steady"), "n": 4}  # null = -inf (a NaN objective)
    assert (tmp_path / "convergence.png").stat().st_size > 10_000
    assert convergence_plot.main([str(config), str(tmp_path / "missing.jsonl")]) == 2
    assert "missing.jsonl" in capsys.readouterr().err


def _dashboard_hosts(client: Any) -> set[str]:
    """The addresses the embedded scheduler's dashboard (its HTTP server) listens on."""
    return {sock.getsockname()[0] for sock in client.cluster.scheduler.http_server._sockets.values()}


def test_the_dashboard_listens_on_loopback_only(local_client: Any) -> None:
    # issue 28 item 12: ":0" bound the unauthenticated dashboard to every interface (0.0.0.0)
    assert _dashboard_hosts(local_client) == {"127.0.0.1"}
    assert local_client.dashboard_link.startswith("http://127.0.0.1:")


def test_another_dashboard_address_is_the_users_choice() -> None:
    from reflexwalk.optimize.dask_pool import dask_client

    with dask_client(n_workers=1, dashboard_address="127.0.0.2:0") as client:
        assert _dashboard_hosts(client) == {"127.0.0.2"}


@pytest.mark.parametrize(("value", "fragment"), [
    ("nonsense", "--dashboard nonsense: expected HOST:PORT"),
    ("127.0.0.1:99999", "--dashboard 127.0.0.1:99999: expected HOST:PORT"),
])
def test_a_bad_dashboard_address_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str], value: str,
                                         fragment: str) -> None:
    from reflexwalk.optimize.cli import main

    assert main([str(write_config(tmp_path)), "--out", str(tmp_path / "run"), "--dashboard", value]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and fragment in err, err
    assert not (tmp_path / "run").exists()


# -- issue 28 item 7: an optimization interrupted at any moment resumes, or starts cleanly --------------------

def _raise_once(function: Any, after: bool = False) -> Any:
    """`function`, raising KeyboardInterrupt (a Ctrl-C) at its first call, before or after doing its work."""
    calls = [0]

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        calls[0] += 1
        if calls[0] == 1 and not after:
            raise KeyboardInterrupt
        value = function(*args, **kwargs)
        if calls[0] == 1:
            raise KeyboardInterrupt
        return value

    return wrapper


INTERRUPTIONS = {
    # before anything of the run is saved (the folder exists, no checkpoint yet)
    "before-the-first-generation": ("reflexwalk.optimize.run.Optimization._freeze_fmu", False),
    "during-the-first-generation": ("reflexwalk.optimize.dask_pool.EvaluationPool.map", False),
    # its records are on disk, the checkpoint not yet: resume was refused, and a new start too
    "between-history-and-checkpoint": ("reflexwalk.optimize.run_folder.RunFolder.append_generation", True),
}


@pytest.mark.parametrize("moment", list(INTERRUPTIONS))
def test_an_interrupt_in_the_first_generation_resumes(tmp_path: Path, local_client: Any,
                                                      monkeypatch: pytest.MonkeyPatch, moment: str) -> None:
    config = load_config(write_config(tmp_path, population=4, generations=2, terrains=1))
    optimize(config, tmp_path / "straight", client=local_client)
    target, after = INTERRUPTIONS[moment]
    owner_path, name = target.rsplit(".", 1)
    module_path, owner_name = owner_path.rsplit(".", 1)
    owner = getattr(__import__(module_path, fromlist=[owner_name]), owner_name)
    monkeypatch.setattr(owner, name, _raise_once(getattr(owner, name), after))
    with pytest.raises(KeyboardInterrupt):
        optimize(config, tmp_path / "run", client=local_client)
    monkeypatch.undo()
    resumed = optimize(config, tmp_path / "run", client=local_client, resume=True)
    assert resumed.generations_done == 2
    assert determined(history(tmp_path / "run")) == determined(history(tmp_path / "straight"))


def test_the_interrupt_message_says_what_was_saved_and_resume_works(
        tmp_path: Path, local_client: Any, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    import logging

    from reflexwalk.optimize import cli, dask_pool

    # the CLI logs to the sys.stderr of its first call; here that is this test's captured one
    monkeypatch.setattr(logging.getLogger("reflexwalk.optimize"), "handlers", [])
    path = write_config(tmp_path, population=4, generations=2, terrains=1)
    argv = [str(path), "--out", str(tmp_path / "run"), "--scheduler", local_client.scheduler.address]
    original = dask_pool.EvaluationPool.map
    monkeypatch.setattr(dask_pool.EvaluationPool, "map", _raise_once(original))
    assert cli.main(argv) == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert "interrupted in generation 1, before any generation was saved" in err
    assert "--resume starts it from the beginning" in err
    monkeypatch.setattr(dask_pool.EvaluationPool, "map", original)

    assert cli.main([*argv, "--resume"]) == 0
    captured = capsys.readouterr()
    assert "resuming" in captured.err and "after 0 of 2 generations" in captured.err, captured.err
    assert "generation 2/2" in captured.out


def test_an_interrupt_before_the_run_folder_exists_says_to_start_again(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    from reflexwalk.optimize import cli
    from reflexwalk.optimize import run as run_module

    def interrupted(*args: Any, **kwargs: Any) -> Any:
        raise KeyboardInterrupt  # e.g. while the embedded cluster starts

    monkeypatch.setattr(run_module, "dask_client", interrupted)
    assert cli.main([str(write_config(tmp_path)), "--out", str(tmp_path / "run")]) == 130
    err = capsys.readouterr().err
    assert "interrupted before anything was saved" in err and "--resume" not in err, err


# -- issue 28 item 11: an error in the CONFIG's start or scenario file names that file -----------------------

def _simulation_config(folder: Path, start: str, scenario: str) -> Path:
    (folder / "start.toml").write_text(start, encoding="utf-8")
    (folder / "p.toml").write_text("[reflex]\nG_SOL = 1.2\n", encoding="utf-8")
    (folder / "s.toml").write_text(f'duration_s = 1.0\nparams = "p.toml"\n{scenario}[terrain]\nkind = "random"\n',
                                   encoding="utf-8")
    path = folder / "config.toml"
    path.write_text('algorithm = "pso"\npopulation = 2\ngenerations = 1\nstart = "start.toml"\nscenario = "s.toml"\n'
                    'duration_s = 1.0\nterrains = 1\n[evaluator]\n'
                    'function = "reflexwalk.optimize.simulation_evaluator:evaluate"\n'
                    '[parameters]\n"reflex.G_VAS" = [0.5, 2.0]\n', encoding="utf-8")
    return path


@pytest.mark.parametrize(("start", "scenario", "fragment"), [
    # before: every evaluation failed on the workers, blamed on "parameter override (--set) of s.toml"
    ("[reflex]\nG_VAS = 1.0\nG_SOL = 99.0\n", "", "start.toml (the start of "),
    # before: every evaluation failed on the workers with the scenario's error; the run went on
    ("[reflex]\nG_VAS = 1.0\n", 'colour = "red"\n', "s.toml: unknown key 'colour'"),
    ("[reflex]\nG_VAS = 1.0\n", '[overrides]\n"reflex.G_SOL" = 99.0\n', "s.toml [overrides]: reflex.G_SOL = 99.0"),
], ids=["start-value", "scenario-key", "scenario-override"])
def test_a_bad_start_or_scenario_of_the_config_names_its_file(tmp_path: Path, local_client: Any, start: str,
                                                              scenario: str, fragment: str) -> None:
    from reflexwalk.errors import UserError

    config = load_config(_simulation_config(tmp_path, start, scenario))
    with pytest.raises(UserError) as info:
        optimize(config, tmp_path / "run", client=local_client)
    assert fragment in str(info.value), info.value
    assert "p.toml" not in str(info.value), "the scenario's parameter file holds no bad value"
    assert not (tmp_path / "run" / "history.jsonl").exists(), "refused before any evaluation"


@pytest.mark.slow  # a Dask cluster of 2 workers: about 20 s
def test_ctrl_c_stops_optimize_without_worker_tracebacks(tmp_path: Path) -> None:
    """The embedded cluster's workers start with SIGINT blocked (dask_pool.sigint_blocked), so the terminal's
    Ctrl-C, sent to the whole process group, reaches only the main process: one line, no worker tracebacks."""
    import os
    import signal
    import subprocess
    import sys
    import time

    from optimize_helpers import write_config

    config = write_config(tmp_path, generations=50, options="work_iterations = 100000")
    proc = subprocess.Popen([sys.executable, "-m", "reflexwalk.cli", "optimize", str(config), "--out",
                             str(tmp_path / "run"), "--workers", "2"], cwd=tmp_path, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 90
    while not (tmp_path / "run" / "checkpoint.json").exists() and time.monotonic() < deadline:
        time.sleep(0.5)
    time.sleep(2.0)  # well inside a generation
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=90)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert "continue with --resume" in err or "--resume" in err, err
