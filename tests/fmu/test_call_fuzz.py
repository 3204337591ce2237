"""Issue 28 item 1: the seeded, bounded FMI 2 call-sequence fuzzer (controller_c/tests/fuzz_calls.c).

It drives instances through random legal and illegal call sequences with parameters across their declared
ranges, inputs in and out of range, non-finite values, communication steps of every size, state round trips,
resets and status calls, and fails on a crash, a hang, a refusal without a log line, fmi2OK with a
non-finite output, or a state of the instance that it refuses back. The quick form runs in the default suite
(about 3 s); the long form builds with AddressSanitizer and UBSan (`pytest -m slow -s
tests/fmu/test_call_fuzz.py`), or run the binary by hand: `rw_call_fuzz SEED SEQUENCES [MAX_CALLS]`.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from reflexwalk.fmu_build import build_fmu
from reflexwalk.fmu_build.build import FMU_C_SOURCES, SOURCE_DIR, fmi2_headers_dir

ROOT = Path(__file__).resolve().parents[2]
COUNTS = re.compile(r"sequences (\d+) calls (\d+) failures (\d+) steps ok (\d+) refused (\d+) "
                    r"non-finite refused (\d+) states restored (\d+) known refusals (\d+)")


def build_fuzzer(out: Path, sanitize: bool) -> Path:
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler on PATH")
    build_fmu(ROOT / "build")  # generates rw_variables.[ch]
    generated = ROOT / "build" / "fmu" / "generated"
    sources = [str(SOURCE_DIR / f) for f in FMU_C_SOURCES if f != "rw_variables.c"]
    flags = (["-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer"]
             if sanitize else ["-O2"])
    subprocess.run([cc, "-std=c99", *flags, "-Wall", "-Wextra", "-Werror", f"-I{SOURCE_DIR}", f"-I{generated}",
                    f"-I{fmi2_headers_dir()}", *sources, str(generated / "rw_variables.c"),
                    str(ROOT / "controller_c" / "tests" / "fuzz_calls.c"), "-lm", "-o", str(out)],
                   check=True, capture_output=True, text=True)
    return out


def run_fuzzer(exe: Path, seed: int, sequences: int, timeout: float) -> re.Match:
    result = subprocess.run([str(exe), str(seed), str(sequences)], capture_output=True, text=True, timeout=timeout)
    assert result.returncode == 0, f"exit {result.returncode}\n{result.stdout}\n{result.stderr[-3000:]}"
    match = COUNTS.search(result.stdout)
    assert match, result.stdout
    assert int(match.group(1)) == sequences and int(match.group(3)) == 0
    assert int(match.group(4)) > 0 and int(match.group(5)) > 0 and int(match.group(7)) > 0, match.group(0)
    return match


def test_call_fuzz_quick(tmp_path: Path) -> None:
    run_fuzzer(build_fuzzer(tmp_path / "rw_call_fuzz", sanitize=False), seed=1, sequences=600, timeout=120)


@pytest.mark.slow
def test_call_fuzz_long_under_sanitizers(tmp_path: Path) -> None:
    exe = build_fuzzer(tmp_path / "rw_call_fuzz_asan", sanitize=True)
    sequences = calls = 0
    for seed in range(1, 6):
        match = run_fuzzer(exe, seed=seed, sequences=3000, timeout=3600)
        sequences += int(match.group(1))
        calls += int(match.group(2))
        print(match.group(0))  # noqa: T201 - the counts are the result of this run (docs/controller.md)
    assert sequences == 15000 and calls > 0
