"""The figure docs/images/cpg_speed_path.png: speeds held along the modulability optimization's command path.

    .venv/bin/python studies/cpg_speed/plot_path.py [--out docs/images/cpg_speed_path.png]

Reads studies/cpg_speed/modulability.toml (the command path), studies/cpg_speed/history.jsonl (every candidate's
`command_speeds_m_s`) and studies/cpg_speed/path.csv (the shipped design's path speeds: generation 2, candidate 7).
The run's fittest design (generation 21, candidate 7, not shipped: it falls 0.04 s after the walk ends, docs/cpg.md)
is drawn for comparison.
"""

from __future__ import annotations

import argparse
import csv
import json
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "images" / "cpg_speed_path.png")
    args = p.parse_args(argv)
    config = tomllib.loads((HERE / "modulability.toml").read_text(encoding="utf-8"))
    commands = config["evaluator"]["options"]["commands"]
    records = [json.loads(line) for line in (HERE / "history.jsonl").read_text(encoding="utf-8").splitlines()]
    with (HERE / "path.csv").open(encoding="utf-8") as fh:
        best = [float(r["steady_speed_m_s"]) for r in csv.DictReader(fh)]
    generations = max(r["generation"] for r in records)
    fig, ax = plt.subplots(figsize=(7, 3.8))
    ax.axhspan(0.75, 1.35, color="0.85", label="paper's 3FBL range 0.75-1.35 m/s (Dzeladini et al. 2014)")
    first = True
    old = None
    for r in records:
        speeds = r["terrains"][0]["summary"].get("command_speeds_m_s") or []
        if r["generation"] == 21 and r["index"] == 7:
            old = speeds
        if speeds:
            ax.plot(range(len(speeds)), speeds, color="tab:blue", alpha=0.15, lw=0.8,
                    label=f"every candidate of the run ({len(records)})" if first else None)
            first = False
    if old:
        ax.plot(range(len(old)), old, "o--", color="0.3", lw=1.5,
                label=f"fittest of {generations} generations (g21 c7, not shipped): {old[0]:.2f}-{old[-1]:.2f} m/s,"
                      " falls at 43.04 s")
    ax.plot(range(len(best)), best, "o-", color="tab:red", lw=2,
            label=f"3fbl_speed (shipped, g2 c7): {best[0]:.2f}-{best[-1]:.2f} m/s")
    ax.set_xticks(range(len(commands)), [f"{w:g} Hz\nmu {m:g}" for w, m in commands])
    ax.set_xlabel("command (omega, mu) along the optimization's path")
    ax.set_ylabel("steady speed held [m/s]")
    ax.set_title(f"Modulability optimization, {generations} generations of {config['population']} (studies/cpg_speed)")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
