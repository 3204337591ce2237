"""FMU state validation under fuzzing (controller_c/tests/fuzz_states.c; docs/controller.md "FMU states").

The harness feeds fmi2DeSerializeFMUstate / fmi2SetFMUstate with random, truncated, extended and bit-flipped
byte strings, headers of another build, and crafted states whose checksum is recomputed after writing extreme
values into the fields that index arrays or count loops. It fails on a crash, a hang (alarm), an accepted
corrupt string that the checksum or header must stop, a refusal without a log line, a refusal that changed the
instance, or an instance that no longer steps bitwise as before. The default test runs the normal build for a
few seconds; the slow one builds the same sources with AddressSanitizer + UBSan and runs thousands of
sequences (`pytest -m slow tests/fmu/test_state_fuzz.py`).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from reflexwalk.fmu_build import build_fmu, cmake_build_dir
from reflexwalk.fmu_build.build import FMU_C_SOURCES, SOURCE_DIR, fmi2_headers_dir

ROOT = Path(__file__).resolve().parents[2]
COUNTS = re.compile(r"sequences (\d+) calls (\d+) failures (\d+) non-finite steps refused (\d+) accepted (.*)")


def _run(exe: Path, seed: int, sequences: int, timeout: float) -> re.Match:
    result = subprocess.run([str(exe), str(seed), str(sequences)], capture_output=True, text=True, timeout=timeout)
    assert result.returncode == 0, f"exit {result.returncode}\n{result.stdout}\n{result.stderr[-3000:]}"
    match = COUNTS.search(result.stdout)
    assert match, result.stdout
    assert int(match.group(1)) == sequences and int(match.group(3)) == 0
    # every kind was tried and the crafted states do get through to the range checks (some accepted)
    kinds = dict(re.findall(r"([a-z ()A-Z]+)=(\d+/\d+)", match.group(5)))
    assert all(int(v.split("/")[1]) > 0 for v in kinds.values()), kinds
    assert int(kinds[" crafted"].split("/")[0]) > 0, kinds
    return match


def test_state_fuzz_default_build() -> None:
    build_fmu(ROOT / "build")  # builds rw_state_fuzz along with the FMU
    _run(cmake_build_dir(ROOT / "build") / "rw_state_fuzz", seed=1, sequences=600, timeout=120)


@pytest.mark.slow
def test_state_fuzz_under_address_and_undefined_behaviour_sanitizers(tmp_path: Path) -> None:
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler on PATH")
    build_fmu(ROOT / "build")
    generated = ROOT / "build" / "fmu" / "generated"
    sources = [str(SOURCE_DIR / f) for f in FMU_C_SOURCES if f != "rw_variables.c"]
    exe = tmp_path / "fuzz_states_asan"
    subprocess.run([cc, "-std=c99", "-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
                    "-fno-omit-frame-pointer", "-Wall", "-Wextra", "-Werror", f"-I{SOURCE_DIR}", f"-I{generated}",
                    f"-I{fmi2_headers_dir()}", *sources, str(generated / "rw_variables.c"),
                    str(ROOT / "controller_c" / "tests" / "fuzz_states.c"), "-lm", "-o", str(exe)],
                   check=True, capture_output=True, text=True)
    total_sequences = total_calls = 0
    for seed in range(1, 5):
        match = _run(exe, seed=seed, sequences=2500, timeout=1800)
        total_sequences += int(match.group(1))
        total_calls += int(match.group(2))
        print(match.group(0))  # noqa: T201 - the counts are the result of this run (docs/controller.md)
    assert total_sequences == 10000 and total_calls > 0
