"""The human-norm figures of BASE and NEW side by side in `reflexwalk compare` (informational, no verdict).

Both walks are scored against the same norm (`--norm`, adults by default; `reflexwalk.gait.norm_score`).
"""

from __future__ import annotations

from typing import Any

from reflexwalk.gait.cycles import human_norm_scores
from reflexwalk.gait.norms import JOINTS
from reflexwalk.runs.trace_io import Trace

JOINT_KEYS = (("r", "r", ".3f"), ("rmse_deg", "RMSE deg", ".1f"), ("rom_ratio", "ROM ratio", ".2f"),
              ("mean_offset_deg", "offset deg", "+.1f"), ("in_band", "in band", ".2f"))
GRF_KEYS = (("first_peak_bw", "1st hump BW", ".2f"), ("trough_bw", "trough BW", ".2f"),
            ("second_peak_bw", "2nd hump BW", ".2f"), ("impact_bw", "impact BW", ".2f"),
            ("stance_pct", "stance %", ".1f"))


def compare_norm(base: Trace, new: Trace, norm: str) -> dict[str, Any]:
    return {"norm": norm, "base": human_norm_scores(base, norm), "new": human_norm_scores(new, norm)}


def _f(value: Any, fmt: str) -> str:
    return format(value, fmt) if isinstance(value, (int, float)) and value == value else "n/a"


def norm_lines(block: dict[str, Any]) -> list[str]:
    base, new = block["base"], block["new"]
    lines = [f"human norm ({base['label']}), BASE -> NEW:"]
    for joint in JOINTS:
        parts = [f"{label} {_f(base[joint][k], fmt)} -> {_f(new[joint][k], fmt)}" for k, label, fmt in JOINT_KEYS]
        lines.append(f"  {joint}: " + ", ".join(parts))
    if isinstance(base.get("grf"), dict) and isinstance(new.get("grf"), dict):
        parts = [f"{label} {_f(base['grf'][k], fmt)} -> {_f(new['grf'][k], fmt)}" for k, label, fmt in GRF_KEYS]
        lines.append("  vertical GRF: " + ", ".join(parts))
    return lines
