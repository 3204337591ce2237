"""`pip install reflexwalk` works outside the repository (issue 18).

Builds the sdist, then the wheel from that sdist (as `python -m build` does), installs the wheel into a fresh
virtual environment and runs the README's commands from an empty folder. The fresh environment gets its
third-party dependencies (numpy, fmpy, exudyn, ...) from this project's environment through a folder of
links that leaves out every reflexwalk entry (the editable install of this checkout), so the wheel's own
reflexwalk is the only one importable there; the test proves it before running anything.
"""

from __future__ import annotations

import filecmp
import json
import os
import re
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
FMU = "NeuromuscularController.fmu"


def _run(cmd: list[str], cwd: Path, env: dict[str, str] | None = None,
         timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def _ok(done: subprocess.CompletedProcess) -> subprocess.CompletedProcess:
    assert done.returncode == 0, f"{done.args} -> {done.returncode}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done


@pytest.fixture(scope="module")
def dist(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("dist")
    # --no-isolation: the build requirements (setuptools, fmpy, cmake) come from this environment, not the network
    _ok(_run([sys.executable, "-m", "build", "--no-isolation", "--outdir", str(out), str(REPO)], cwd=out))
    (wheel,) = out.glob("reflexwalk-*.whl")
    (sdist,) = out.glob("reflexwalk-*.tar.gz")
    return {"wheel": wheel, "sdist": sdist}


@pytest.fixture(scope="module")
def fresh(dist: dict[str, Path], tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("fresh")
    venv = root / "venv"
    _ok(_run([sys.executable, "-m", "venv", "--without-pip", str(venv)], cwd=root))
    python = venv / "bin" / "python"
    site = Path(_ok(_run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                         cwd=root)).stdout.strip())
    # the project's third-party packages, minus this checkout's editable reflexwalk (its finder, .pth, dist-info)
    deps = root / "deps"
    deps.mkdir()
    for entry in Path(sysconfig.get_paths()["purelib"]).iterdir():
        if entry.name.startswith(("reflexwalk", "__editable__")) or entry.suffix == ".pth":
            continue
        (deps / entry.name).symlink_to(entry)
    (site / "project_deps.pth").write_text(f"{deps}\n")
    # pip would have put the cmake dependency's command next to the interpreter, where fmu_build looks for it
    (venv / "bin" / "cmake").symlink_to(Path(sys.executable).parent / "cmake")
    _ok(_run([sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps", "--no-index",
              "--disable-pip-version-check", "--quiet", str(dist["wheel"])], cwd=root))
    work = root / "work"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in {"PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME"}}
    env.update(PATH=f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}", HOME=str(root / "home"),
               XDG_CACHE_HOME=str(root / "cache"), MPLBACKEND="Agg")
    return {"venv": venv, "python": python, "site": site, "work": work, "env": env, "cache": root / "cache"}  # type: ignore[dict-item]


def _snapshot(folder: Path) -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in folder.rglob("*") if p.is_file() and not p.is_symlink()}


def test_wheel_contents_and_tag(dist: dict[str, Path]) -> None:
    from packaging.tags import sys_tags
    from packaging.utils import parse_wheel_filename

    from reflexwalk.fmu_build.wheel_tag import read_elf_needs

    names = set(zipfile.ZipFile(dist["wheel"]).namelist())
    shipped = {
        "reflexwalk/data/fmu/" + FMU, "reflexwalk/data/controller_c/CMakeLists.txt",
        "reflexwalk/gait/norm_data/Schwartz2008_sagittal_bands.csv", "reflexwalk/fmu_build/variables.py",
        *(f"reflexwalk/data/scenarios/{p.name}" for p in (REPO / "scenarios").glob("*.toml")),
        *(f"reflexwalk/data/params/{p.relative_to(REPO / 'params')}" for p in (REPO / "params").rglob("*")
          if p.is_file()),  # with the families' subfolders (fbl_paper/)
        *(f"reflexwalk/data/controller_c/src/{p.name}" for p in (REPO / "controller_c" / "src").iterdir()),
    }
    assert shipped <= names, sorted(shipped - names)
    # the binaries are the FMU's and the compiled exchange step beside its sources (built from them, so named by
    # their hash); everything else is Python source or data
    from reflexwalk.native.library import library_name

    assert [n for n in names if n.endswith((".so", ".pyd", ".dylib"))] == [f"reflexwalk/native/{library_name()}"]
    assert {"reflexwalk/native/exchange.c", "reflexwalk/native/exchange.h"} <= names
    # the tag names the newest glibc the FMU's binary imports, and this machine's pip accepts it
    with zipfile.ZipFile(dist["wheel"]) as z, zipfile.ZipFile(z.open("reflexwalk/data/fmu/" + FMU)) as fmu:
        needs = read_elf_needs(fmu.read("binaries/linux64/NeuromuscularController.so"))
        exchange_needs = read_elf_needs(z.read(f"reflexwalk/native/{library_name()}"))
    assert exchange_needs.glibc <= needs.glibc  # so the FMU's tag covers the exchange step too
    _, _, _, tags = parse_wheel_filename(dist["wheel"].name)
    assert {(t.interpreter, t.abi) for t in tags} == {("py3", "none")}
    glibc = max(needs.glibc, (2, 5))  # PEP 600: no x86_64 tag names an older glibc than manylinux1's
    assert f"manylinux_{glibc[0]}_{glibc[1]}_x86_64" in {t.platform for t in tags}
    assert set(tags) & set(sys_tags())
    # the sdist is a source tree of its own: the folders users and docs name, and the build hook
    members = {m.split("/", 1)[1] for m in __import__("tarfile").open(dist["sdist"]).getnames() if "/" in m}
    assert {"build_backend.py", "scenarios/walk_flat.toml", "params/gh2010.toml", "controller_c/CMakeLists.txt",
            "fmu_build/variables.py", "orchestration/resources.py"} <= members


def test_fresh_environment_runs_the_wheel(fresh: dict, tmp_path: Path) -> None:
    python, env, work, site = fresh["python"], fresh["env"], fresh["work"], fresh["site"]
    # proof that the wheel's reflexwalk is the one that runs: its files, its data, no path into this checkout
    probe = _ok(_run([str(python), "-c", "import json, sys, reflexwalk, reflexwalk.resources as r; print(json.dumps("
                      "{'file': reflexwalk.__file__, 'data': str(r.data_dir()), 'checkout': str(r.checkout_root()), "
                      "'path': sys.path, 'finders': [repr(f) for f in sys.meta_path]}))"], cwd=work, env=env))
    info = json.loads(probe.stdout)
    assert Path(info["file"]).is_relative_to(site), info["file"]
    assert info["data"] == str(site / "reflexwalk" / "data") and info["checkout"] == "None"
    assert not [p for p in info["path"] if p.startswith(str(REPO))], info["path"]
    assert not [f for f in info["finders"] if "editable" in f.lower()], info["finders"]
    before = _snapshot(site)

    walk = _ok(_run(["reflexwalk", "walk", "--duration", "2"], cwd=work, env=env))
    assert "walked 2.0 s without falling" in walk.stdout, walk.stdout
    # the shipped exchange step ran (nothing was compiled: see the cache check at the end)
    assert json.loads((work / "runs" / "walk" / "trace.json").read_text())["master"] == "native"
    # the same model as the checkout's: the shipped FMU's walk is bit for bit the checkout's
    reference = tmp_path / "reference"
    _ok(_run([sys.executable, "-m", "reflexwalk.cli", "walk", "--duration", "2", "--out", str(reference)],
             cwd=REPO))
    assert (work / "runs" / "walk" / "trace.csv").read_bytes() == (reference / "trace.csv").read_bytes()

    _ok(_run(["reflexwalk", "init", "examples"], cwd=work, env=env))
    for folder in ("scenarios", "params"):  # every file, with the families' subfolders (params/fbl_paper/)
        names = sorted(str(p.relative_to(REPO / folder)) for p in (REPO / folder).rglob("*") if p.is_file())
        copied = work / "examples" / folder
        assert sorted(str(p.relative_to(copied)) for p in copied.rglob("*") if p.is_file()) == names
        match, mismatch, errors = filecmp.cmpfiles(REPO / folder, work / "examples" / folder, names, shallow=False)
        assert not mismatch and not errors

    run = _ok(_run(["reflexwalk", "run", "walk_slopes", "--duration", "1"], cwd=work, env=env))
    assert "walked 1.0 s without falling" in run.stdout, run.stdout
    summary = json.loads((work / "runs" / "walk_slopes" / "summary.json").read_text())
    assert summary["duration_s"] == pytest.approx(1.0)

    wrong = _run(["reflexwalk", "run", "walk_slopes", "--params", "no_such_set"], cwd=work, env=env)
    assert wrong.returncode == 2 and len(wrong.stderr.strip().splitlines()) == 1, wrong.stderr
    assert "fbl_paper/sol01" in wrong.stderr and "gh2010" in wrong.stderr

    build = _ok(_run(["reflexwalk", "build"], cwd=work, env=env))
    assert build.stdout.strip() == str(site / "reflexwalk" / "data" / "fmu" / FMU)
    assert re.search(r"shipped in the wheel", build.stderr), build.stderr

    # nothing was written into the installed package, nothing compiled, outputs only under the current folder
    assert _snapshot(site) == before
    assert not (fresh["cache"] / "reflexwalk").exists()  # (matplotlib keeps its font cache there too)
    assert sorted(p.name for p in work.iterdir()) == ["examples", "runs"]


@pytest.mark.slow
def test_installed_build_force_compiles_the_shipped_sources(fresh: dict) -> None:
    """`reflexwalk build --force` in the fresh environment compiles the wheel's C sources into the user cache,
    and runs use that FMU from then on (needs a C compiler; CMake comes from the project's dependencies)."""
    python, env, work, site = fresh["python"], fresh["env"], fresh["work"], fresh["site"]
    before = _snapshot(site)
    from reflexwalk import __version__

    cached = fresh["cache"] / "reflexwalk" / __version__ / FMU
    build = _ok(_run(["reflexwalk", "build", "--force"], cwd=work, env=env))
    assert build.stdout.strip() == str(cached) and cached.is_file()
    used = _ok(_run([str(python), "-c", "import reflexwalk.resources as r; print(r.default_fmu_path())"],
                    cwd=work, env=env))
    assert used.stdout.strip() == str(cached)
    walk = _ok(_run(["reflexwalk", "walk", "--duration", "1", "--out", "runs/cached"], cwd=work, env=env))
    assert "walked 1.0 s without falling" in walk.stdout, walk.stdout
    assert _snapshot(site) == before
