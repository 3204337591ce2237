"""Issue 28 item 6: a stop signal at any moment of an output folder's write ends in exactly one of two states,
the complete new contents or the previous folder unchanged, with nothing else left beside it, and the
command says which.

The signals are real ones, sent to a helper thread: in a process with threads (NumPy's BLAS pool, exudyn)
that is where the kernel may deliver a `kill`, and Python then runs the handler in the main thread at its next
line, wherever that is. Each test sends one at one step of the write. Before the fix, blocking the signals
with pthread_sigmask in the main thread did not hold them: a signal while the old contents were deleted
left half of them in a temporary folder, and a signal just after the exchange made a complete run end as
"stopped".
"""

from __future__ import annotations

import os
import queue
import shutil
import signal
import tempfile
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
from test_run_folder import _fill_new, _previous_run, snapshot

from reflexwalk.runs import atomic, interrupt
from reflexwalk.runs import folder as folder_module
from reflexwalk.runs.folder import OutputFolder
from reflexwalk.runs.output import is_run_file

NEW = {"summary.json": b"new", "trace.json": b"new"}


class OtherThread:
    """A thread that takes a signal for this process when asked (as `kill PID` may hand it to any thread)."""

    def __init__(self) -> None:
        self.requests: queue.Queue[int | None] = queue.Queue()
        self.done = threading.Event()
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self) -> None:
        while (sig := self.requests.get()) is not None:
            signal.pthread_kill(threading.get_ident(), sig)
            self.done.set()

    def send(self, sig: int) -> None:
        self.done.clear()
        self.requests.put(sig)
        assert self.done.wait(10)

    def stop(self) -> None:
        self.requests.put(None)
        self.thread.join(10)


@pytest.fixture(params=["SIGINT", "SIGTERM"])
def stop_signal(request: pytest.FixtureRequest) -> Iterator[tuple[int, OtherThread]]:
    """The CLI's handlers (interrupt.installed), SIGINT raising as in a terminal, and the signalling thread."""
    old_int = signal.signal(signal.SIGINT, signal.default_int_handler)  # pytest may run with SIGINT ignored
    other = OtherThread()
    try:
        with interrupt.installed():
            yield getattr(signal, request.param), other
    finally:
        other.stop()
        signal.signal(signal.SIGINT, old_int)


def _after_call(function: Callable[..., Any], send: Callable[[], None], call: int = 1,
                before: bool = False) -> Callable[..., Any]:
    """`function`, sending the signal just before or just after its `call`-th call."""
    calls = [0]

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        calls[0] += 1
        if before and calls[0] == call:
            send()
        value = function(*args, **kwargs)
        if not before and calls[0] == call:
            send()
        return value

    return wrapper


# (name, how to hook the step) for every step of a write; `send` sends the signal at that step
STEPS: dict[str, Callable[[pytest.MonkeyPatch, Callable[[], None]], None]] = {
    "making-the-temporary-folder": lambda mp, send: mp.setattr(
        folder_module, "tempfile", SimpleNamespace(mkdtemp=_after_call(tempfile.mkdtemp, send))),
    "filling": lambda mp, send: None,  # sent by the fill itself, below
    "before-the-exchange": lambda mp, send: mp.setattr(
        folder_module, "_exchange", _after_call(folder_module._exchange, send, before=True)),
    "just-after-the-exchange": lambda mp, send: mp.setattr(
        folder_module, "_exchange", _after_call(folder_module._exchange, send)),
    "deleting-the-old-contents": lambda mp, send: mp.setattr(
        folder_module, "shutil", SimpleNamespace(rmtree=_after_call(_rmtree_one_file_at_a_time, send),
                                                 copytree=shutil.copytree)),
    "fsync-of-the-parent": lambda mp, send: mp.setattr(
        folder_module, "_fsync_dir", _after_call(folder_module._fsync_dir, send, call=2)),
    "between-the-two-renames": lambda mp, send: (
        mp.setattr(folder_module, "_exchange", lambda a, b: False),
        mp.setattr(os, "rename", _after_call(os.rename, send))),
}


def _rmtree_one_file_at_a_time(path: Path, ignore_errors: bool = False) -> None:
    """shutil.rmtree as Python code, one unlink per line (a signal can land between any two)."""
    for entry in sorted(Path(path).iterdir()):
        entry.unlink()
    Path(path).rmdir()


@pytest.mark.parametrize("step", list(STEPS))
def test_a_signal_at_any_step_leaves_the_new_folder_or_the_old_one_and_nothing_else(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, stop_signal: tuple[int, OtherThread], step: str) -> None:
    sig, other = stop_signal
    out = _previous_run(tmp_path)
    before = snapshot(out)
    folder = OutputFolder(out, owned=is_run_file)

    def send() -> None:
        other.send(sig)

    STEPS[step](monkeypatch, send)

    def fill(tmp: Path) -> str:
        if step == "filling":
            send()
        return _fill_new(tmp)

    with pytest.raises(KeyboardInterrupt):
        folder.write(fill)
    monkeypatch.undo()
    state = snapshot(out)
    assert state in (before, NEW), "a mix of two runs"
    assert sorted(os.listdir(tmp_path)) == ["run"], "nothing is left beside the folder"
    assert folder.written == (state == NEW), "the folder says which of the two states it is in"
    if step not in ("making-the-temporary-folder", "filling"):
        assert state == NEW, "once the swap has begun, it finishes"


def test_a_signal_in_the_probe_leaves_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                              stop_signal: tuple[int, OtherThread]) -> None:
    sig, other = stop_signal
    monkeypatch.setattr(folder_module, "tempfile",
                        SimpleNamespace(mkdtemp=_after_call(tempfile.mkdtemp, lambda: other.send(sig))))
    with pytest.raises(KeyboardInterrupt):
        OutputFolder(tmp_path / "run").probe()
    assert os.listdir(tmp_path) == []


def test_a_signal_as_an_atomic_file_is_begun_leaves_no_temporary_file(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, stop_signal: tuple[int, OtherThread]) -> None:
    sig, other = stop_signal
    monkeypatch.setattr(atomic, "tempfile",
                        SimpleNamespace(mkstemp=_after_call(tempfile.mkstemp, lambda: other.send(sig))))
    (tmp_path / "f.json").write_text("old")
    with pytest.raises(KeyboardInterrupt):
        atomic.write_text_atomic(tmp_path / "f.json", "new")
    assert os.listdir(tmp_path) == ["f.json"] and (tmp_path / "f.json").read_text() == "old"


def test_a_signal_after_the_swap_is_still_a_stop(tmp_path: Path, stop_signal: tuple[int, OtherThread],
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    """Holding a signal does not drop it: it stops the command once the folder is in place."""
    sig, other = stop_signal
    monkeypatch.setattr(folder_module, "_exchange",
                        _after_call(folder_module._exchange, lambda: other.send(sig)))
    out = _previous_run(tmp_path)
    with pytest.raises(KeyboardInterrupt):
        OutputFolder(out, owned=is_run_file).write(_fill_new)
    assert interrupt.received() == signal.Signals(sig).name


@pytest.mark.parametrize("when", ["before-the-swap", "during-the-swap"])
def test_the_command_says_which_state_dir_is_in(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture, when: str) -> None:
    """`reflexwalk run` stopped by SIGTERM while it writes DIR: before, it said "stopped" although the run
    was complete and in DIR; now the line says what DIR holds."""
    import json

    from test_no_run_lost import PARAMS

    import reflexwalk.runs.output as output
    from reflexwalk.cli import main

    monkeypatch.setattr(output, "write_report", lambda path, *a, **k: Path(path).write_bytes(b"\x89PNG stub"))
    other = OtherThread()
    try:
        def send() -> None:
            other.send(signal.SIGTERM)

        if when == "during-the-swap":
            monkeypatch.setattr(folder_module, "_exchange", _after_call(folder_module._exchange, send))
        else:
            monkeypatch.setattr(output, "write_trace", _after_call(output.write_trace, send))
        out = _previous_run(tmp_path)
        before = snapshot(out)
        scenario = tmp_path / "s.toml"
        scenario.write_text(f'duration_s = 0.05\nparams = "{PARAMS}"\n', encoding="utf-8")
        status = main(["run", str(scenario), "--out", str(out)])
    finally:
        other.stop()
    assert status == 143
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert sorted(os.listdir(tmp_path)) == ["run", "s.toml"]
    if when == "during-the-swap":
        assert last.endswith(f"stopped by SIGTERM while writing the run; {out} holds the complete new run"), last
        assert json.loads((out / "summary.json").read_text())["complete"] is True
    else:
        assert last.endswith(f"stopped by SIGTERM while writing the run; {out} is left as it was"), last
        assert snapshot(out) == before
