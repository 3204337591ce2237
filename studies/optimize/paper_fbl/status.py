"""Where the ten paper-procedure FBL runs stand: one row per seed from its run folder (checkpoint and history).

    .venv/bin/python studies/optimize/paper_fbl/status.py          # prints the table, writes status.md

A run folder is `studies/optimize/paper_fbl/seedNN/` (made by `reflexwalk optimize seedNN.toml --out seedNN`).
Per run: generations done of those configured, evaluations (candidate x terrain), simulated seconds, the best
candidate's stage and value (stage 4 "energy": the value is minus the worst terrain's cost of transport in
J/(kg m)), and the share of evaluations that walked the whole 20 s.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

HERE = Path(__file__).resolve().parent


def run_row(config_path: Path) -> dict:
    config = tomllib.loads(config_path.read_text())
    folder = HERE / config_path.stem
    row = {"seed": config["seed"], "config": config_path.name, "generations": config["generations"],
           "done": 0, "evaluations": 0, "simulated_s": 0.0, "walked_share": float("nan"), "best": "not started"}
    checkpoint = folder / "checkpoint.json"
    if not checkpoint.is_file():
        return row
    state = json.loads(checkpoint.read_text())
    history = folder / "history.jsonl"  # absent until the first generation is done
    lines = history.read_text().splitlines() if history.is_file() else []
    records = [json.loads(line) for line in lines if line.strip()]
    records = records[: state["records"]]  # lines after the checkpoint belong to an unfinished generation
    walks = [t for r in records for t in r["terrains"] if t.get("summary")]
    best = state.get("best") or {}
    value = best.get("value")
    row.update(done=state["generations_done"], evaluations=len(walks),
               simulated_s=sum(float(t["summary"]["duration_s"]) for t in walks),
               walked_share=sum(not t["summary"]["fell"] for t in walks) / max(1, len(walks)),
               best=(f"stage {best.get('stage')}, value {value:.3f} (generation {best.get('generation')})"
                     if value is not None else "-"))
    return row


def main() -> None:
    rows = [run_row(p) for p in sorted(HERE.glob("seed[0-9][0-9].toml"))]
    lines = ["| seed | generations | evaluations | simulated (s) | walked 20 s | best |", "|---|---|---|---|---|---|"]
    for r in rows:
        share = "-" if r["evaluations"] == 0 else f"{100 * r['walked_share']:.0f} %"
        lines.append(f"| {r['seed']} | {r['done']} of {r['generations']} | {r['evaluations']} | "
                     f"{r['simulated_s']:.0f} | {share} | {r['best']} |")
    text = "\n".join(lines) + "\n"
    (HERE / "status.md").write_text(text)
    print(text, end="")


if __name__ == "__main__":
    main()
