"""The repository stands on its own: no reference to notes it does not contain, every relative link in the
docs resolves, and the import rules of docs/architecture.md hold."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

# Notes the first developers worked from; they are not part of this repository, so no file may name them.
FORBIDDEN_NAMES = ("model_facts", "walking_notes", "exudyn_notes", "fmi_quality", "shared/")
BINARY_SUFFIXES = {".png", ".svg", ".gif", ".mp4", ".fmu", ".pdf", ".zip", ".gz", ".so", ".dll", ".dylib"}


def tracked_files() -> list[Path]:
    """Files git tracks (falls back to a walk when the checkout has no git metadata)."""
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True).stdout
        return [REPO / name for name in out.decode().split("\0") if name]
    except (OSError, subprocess.CalledProcessError):
        skip = {".git", ".venv", "build", "runs", "__pycache__"}
        return [p for p in REPO.rglob("*") if p.is_file() and not (set(p.relative_to(REPO).parts) & skip)]


def test_no_file_names_a_note_outside_the_repository() -> None:
    offenders = []
    for path in tracked_files():
        if path == Path(__file__).resolve() or path.suffix in BINARY_SUFFIXES or not path.is_file():
            continue
        try:
            text = path.read_text(encoding="utf-8").lower()
        except UnicodeDecodeError:
            continue
        for name in FORBIDDEN_NAMES:
            for line_no, line in enumerate(text.splitlines(), 1):
                if name in line:
                    offenders.append(f"{path.relative_to(REPO)}:{line_no}: names {name!r}")
    assert not offenders, "\n".join(offenders)


LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def markdown_files() -> list[Path]:
    return [REPO / "README.md", *sorted((REPO / "docs").rglob("*.md")), *sorted((REPO / "params").glob("*.md"))]


def test_every_relative_link_in_the_docs_resolves() -> None:
    broken = []
    for md in markdown_files():
        text = md.read_text(encoding="utf-8")
        text = re.sub(r"```.*?```", "", text, flags=re.S)  # links inside code blocks are examples
        for target in LINK.findall(text):
            if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
                continue  # web address, mailto, or an anchor on the same page
            path = target.split("#", 1)[0]
            if not (md.parent / path).exists():
                broken.append(f"{md.relative_to(REPO)}: link to {target!r} does not resolve")
    assert not broken, "\n".join(broken)


def test_the_link_checker_finds_a_broken_link(tmp_path: Path) -> None:
    """The checker's pattern sees ordinary and image links (so the test above can fail)."""
    found = LINK.findall("see [the model](model.md#3-muscle) and ![walk](images/x.png \"title\")")
    assert found == ["model.md#3-muscle", "images/x.png"]


# --- import rules (docs/architecture.md, "Who may import whom") ------------------------------------------

#: Past a dozen modules a folder is grouped by concept into subpackages (docs/architecture.md, "Folders").
MAX_MODULES = 12


def oversized_folders(root: Path, limit: int = MAX_MODULES) -> list[str]:
    """Folders under `root` (and `root` itself) with more than `limit` .py files directly in them."""
    folders = sorted({path.parent for path in root.rglob("*.py")})
    counts = {str(folder.relative_to(root.parent)): len(list(folder.glob("*.py"))) for folder in folders}
    return [f"{name}: {n} .py files (at most {limit})" for name, n in counts.items() if n > limit]


def test_no_package_folder_has_more_than_a_dozen_modules() -> None:
    big = oversized_folders(REPO / "orchestration")
    assert not big, "group these folders by concept into subpackages:\n" + "\n".join(big)


def test_the_folder_size_check_sees_a_big_folder(tmp_path: Path) -> None:
    for i in range(13):
        (tmp_path / "pkg" / "big").mkdir(parents=True, exist_ok=True)
        (tmp_path / "pkg" / "big" / f"m{i}.py").write_text("")
    (tmp_path / "pkg" / "m.py").write_text("")
    assert oversized_folders(tmp_path / "pkg") == ["pkg/big: 13 .py files (at most 12)"]
    assert oversized_folders(tmp_path / "pkg", limit=13) == []


def test_every_package_folder_is_shipped() -> None:
    """A subpackage missing from pyproject.toml's `packages` would be left out of the wheel."""
    import tomllib

    listed = set(tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]["packages"])
    folders = {path.parent for path in (REPO / "orchestration").rglob("*.py")}
    names = {".".join(["reflexwalk", *folder.relative_to(REPO / "orchestration").parts]) for folder in folders}
    assert names <= listed, sorted(names - listed)


STDLIB = set(sys.stdlib_module_names)


def imported_modules(path: Path) -> list[tuple[str, int]]:
    """Top-level names of absolute imports, and '.'-prefixed names of relative ones, with line numbers."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found: list[tuple[str, int]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            found.append(("." * node.level + (node.module or ""), node.lineno))
    return found


def third_party(name: str) -> str | None:
    top = name.split(".")[0]
    return None if name.startswith(".") or top in STDLIB or top == "__future__" else top


def imports_of(folder: str, exclude: set[Path] = frozenset()) -> list[tuple[Path, str, int]]:
    return [(path, name, line) for path in sorted((REPO / folder).rglob("*.py")) if path not in exclude
            for name, line in imported_modules(path)]


def violations(folder: str, allowed_third_party: set[str]) -> list[str]:
    """Imports of third-party packages outside the allowed set (the package may import itself relatively)."""
    return [f"{path.relative_to(REPO)}:{line}: imports {name}" for path, name, line in imports_of(folder)
            if (top := third_party(name)) is not None and top not in allowed_third_party]


def test_mechanics_knows_nothing_of_fmi_or_the_master() -> None:
    """Absolute imports of reflexwalk count as third party here, so the body cannot reach the master."""
    assert not violations("mechanics", {"numpy", "exudyn"})


def test_fmu_build_knows_nothing_of_the_body_or_the_master() -> None:
    assert not violations("fmu_build", {"fmpy"})


def test_the_rule_checker_sees_a_forbidden_import(tmp_path: Path) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text("import os\nfrom reflexwalk.simulation import simulate\nfrom .body import Mechanics\n")
    assert [third_party(n) for n, _ in imported_modules(bad)] == [None, "reflexwalk", None]


def test_only_the_mechanics_imports_exudyn() -> None:
    bad = [f"{p.relative_to(REPO)}:{line}: imports {n}" for p, n, line in imports_of("orchestration")
           if n.split(".")[0] == "exudyn"]
    assert not bad, "\n".join(bad)


def test_only_the_master_talks_fmi() -> None:
    """fmpy is used by the FMU side of the master (controller.py, fmu_interface.py) and by fmu_build."""
    master = {REPO / "orchestration" / "controller.py", REPO / "orchestration" / "fmu_interface.py"}
    bad = [f"{p.relative_to(REPO)}:{line}: imports {n}" for p, n, line in imports_of("orchestration", master)
           if n.split(".")[0] == "fmpy"]
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("folder", ["gait", "compare"])
def test_analysis_works_on_traces_not_on_the_simulation(folder: str) -> None:
    """Gait analysis and comparison read traces; they never run the master or the body."""
    master = ("simulation", "controller", "fmu_interface", "mechanics.body", "cli")
    bad = []
    for path in sorted((REPO / "orchestration" / folder).rglob("*.py")):
        for name, line in imported_modules(path):
            bare = name.lstrip(".").removeprefix("reflexwalk.")
            if any(bare == m or bare.startswith(m + ".") for m in master):
                bad.append(f"{path.relative_to(REPO)}:{line}: imports {name}")
    assert not bad, "\n".join(bad)


def test_the_core_master_does_not_reach_into_the_studies() -> None:
    """The run's own layer (simulation, scenario, parameter files, FMU, native step) imports no study package:
    what a model needs to run (e.g. its speed map) lives with the model."""
    core = [REPO / "orchestration" / f"{name}.py" for name in ("simulation", "scenario", "params", "controller",
                                                               "fmu_interface", "config_tables", "resources")]
    core += sorted((REPO / "orchestration" / "native").glob("*.py"))
    studies = ("cpg", "optimize", "reproduce", "robustness", "visual", "compare")
    bad = []
    for path in core:
        for name, line in imported_modules(path):
            bare = name.lstrip(".").removeprefix("reflexwalk.")
            if any(bare == m or bare.startswith(m + ".") for m in studies):
                bad.append(f"{path.relative_to(REPO)}:{line}: imports {name}")
    assert not bad, "\n".join(bad)


def import_cycles(folder: Path) -> list[list[str]]:
    """Cycles among the modules of one package folder through their relative imports (anywhere in a module,
    also inside functions: a deferred import is still a circle for the reader)."""
    modules = {p.stem: p for p in folder.glob("*.py")}
    graph = {name: {n.lstrip(".").split(".")[0] for n, _ in imported_modules(p)
                    if n.startswith(".") and not n.startswith("..") and n.lstrip(".").split(".")[0] in modules}
             for name, p in modules.items()}
    cycles, done = [], set()

    def visit(node: str, path: list[str]) -> None:
        for nxt in sorted(graph[node]):
            if nxt in path:
                cycle = path[path.index(nxt):]
                if frozenset(cycle) not in done:
                    done.add(frozenset(cycle))
                    cycles.append([*cycle, nxt])
            else:
                visit(nxt, [*path, nxt])

    for name in sorted(graph):
        visit(name, [name])
    return cycles


@pytest.mark.parametrize("folder", ["optimize/selection", "native", "runs", "gait"])
def test_no_import_circle_inside_a_package(folder: str) -> None:
    assert not import_cycles(REPO / "orchestration" / folder)


def test_the_circle_checker_sees_a_circle(tmp_path: Path) -> None:
    (tmp_path / "a.py").write_text("from .b import X\n")
    (tmp_path / "b.py").write_text("def f():\n    from .a import Y\n")
    assert import_cycles(tmp_path) == [["a", "b", "a"]]


def test_only_the_fmi_glue_includes_the_fmi_headers() -> None:
    """The model core (controller_c/src) is plain C99 on libc/libm; the FMI API lives in *_glue.c only."""
    fmi_header = re.compile(r'#\s*include\s*[<"](fmi[23]\w*\.h)[>"]')
    std_header = re.compile(r"#\s*include\s*<(\w+)\.h>")
    allowed_std = {"math", "string", "stdlib", "stdio", "stddef", "stdint", "stdarg", "float", "limits", "stdbool"}
    bad = []
    for path in sorted((REPO / "controller_c" / "src").glob("*.[ch]")):
        text = path.read_text(encoding="utf-8")
        if fmi_header.search(text) and not path.stem.endswith("_glue"):
            bad.append(f"{path.name}: includes an FMI header outside the glue")
        if not path.stem.endswith("_glue"):
            bad += [f"{path.name}: includes <{h}.h>" for h in std_header.findall(text) if h not in allowed_std]
    assert not bad, "\n".join(bad)
