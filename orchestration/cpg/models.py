"""The five 3FBL models of Table 3 (paper section 2.6) as FMU parameter maps, and their parameter files.

Table 3 gives per pathway the CPG type and 1 - alpha (the share of the CPG). fdb_min also replaces
VAS <- contralateral load and HF <- trunk lean by cst predictors (table note); the table gives no
level for them, here they are fully replaced (1 - alpha = 1). HF <- HAM length in fdb_min is listed as
"Osc 0.0": an oscillator that does not act (alpha = 1).

Deviation: the table note also replaces HF <- trunk lean by a cst predictor in fdb_min. With this FBL
gait that makes fdb_min fall about 2 s after the CPGs engage (tried 1 - alpha = 1.0 and 0.9), so the
trunk-lean pathway stays pure feedback here (docs/cpg.md).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from .pathways import PATHWAYS, TYPE_CODE, pathway


@dataclass(frozen=True)
class CpgSetting:
    kind: str  # "osc" or "cst"
    beta: float  # 1 - alpha, the CPG share


TABLE3: dict[str, dict[str, CpgSetting]] = {
    "ankle": {"SOL_from_SOL_force": CpgSetting("osc", 0.5), "GAS_from_GAS_force": CpgSetting("osc", 0.5)},
    "biArt": {"HAM_from_HAM_force": CpgSetting("osc", 0.5)},
    "hipA": {"HAM_from_HAM_force": CpgSetting("osc", 0.5), "HF_from_HF_length": CpgSetting("osc", 0.5),
             "GLU_from_GLU_force": CpgSetting("osc", 0.5), "HF_from_HAM_length": CpgSetting("osc", 0.5)},
    "hipB": {"HAM_from_HAM_force": CpgSetting("osc", 0.5), "HF_from_HF_length": CpgSetting("osc", 0.5)},
    "fdb_min": {
        "TA_from_SOL_force": CpgSetting("cst", 0.9), "TA_from_TA_length": CpgSetting("cst", 0.9),
        "GAS_from_GAS_force": CpgSetting("cst", 0.9), "HAM_from_HAM_force": CpgSetting("osc", 1.0),
        "HF_from_HF_length": CpgSetting("osc", 1.0), "GLU_from_GLU_force": CpgSetting("osc", 1.0),
        "HF_from_HAM_length": CpgSetting("osc", 0.0),
        "VAS_from_contralateral_load": CpgSetting("cst", 1.0),
    },
}
#: Beyond the paper: 3FBL_hipB plus a cst predictor for half of SOL <- SOL force. mu then also scales half of
#: the soleus push-off drive (the pathway that sets speed and stride most, Figure 6B and studies/cpg_alpha), while
#: omega reshapes the hip patterns. Found by a coarse 6 x 6 omega x mu exploration of four hipB variants
#: (docs/cpg.md, "A model for speed modulation").
EXTRA_MODELS: dict[str, dict[str, CpgSetting]] = {
    "hipB_SOLcst": {**TABLE3["hipB"], "SOL_from_SOL_force": CpgSetting("cst", 0.5)},
}
ALL_SETTINGS = {**TABLE3, **EXTRA_MODELS}
#: The models with a parameter file params/3fbl_<model>.toml (fdb_min: the procedure with the gait criterion and the
#: osc predictor tried first, fdb_min_robust: the same that also survives +-35 N trunk pushes (fdbmin --push 35),
#: fdb_min_paper_kinds: the same with the paper's kinds, fdb_min_sol_first: the paper's
#: kinds with the other order of fdb_min_search.ORDERS; fdb_min_limping: the search without the gait criterion,
#: issue 17; speed: the co-optimized modulability design, studies/cpg_speed_coopt; speed_mixing: the first
#: modulability design, mixing only, studies/cpg_speed; speed_direct: the design whose every command also walks when
#: started directly, studies/cpg_speed_direct).
MODELS = (*TABLE3, *EXTRA_MODELS, "fdb_min_table3", "fdb_min_paper_kinds", "fdb_min_robust", "fdb_min_sol_first",
          "fdb_min_limping", "speed", "speed_mixing", "speed_direct")
#: Feedback pathways of the FBL (the 15 interneurons of Table 1), for the "all feedbacks" activity.
N_FEEDBACKS = 15


def cpg_parameters(settings: Mapping[str, CpgSetting]) -> dict[str, float | int]:
    """type and alpha of every CPG pathway (none / alpha = 1 where `settings` has no entry)."""
    values: dict[str, float | int] = {}
    for p in PATHWAYS:
        s = settings.get(p.name)
        values[f"cpg.{p.name}.type"] = TYPE_CODE[s.kind] if s else 0
        values[f"cpg.{p.name}.alpha"] = round(1.0 - s.beta, 12) if s else 1.0
    for name in settings:
        pathway(name)  # refuses unknown names
    return values


def passive_parameters() -> dict[str, float | int]:
    """Every CPG pathway an oscillator that does not act (alpha = 1): the section 3.2.1 check."""
    return cpg_parameters({p.name: CpgSetting("osc", 0.0) for p in PATHWAYS})


def feedback_activity(settings: Mapping[str, CpgSetting]) -> dict[str, float]:
    """Paper 2.6: sum(alpha_i) / N over the 9 muscle-sensor pathways and over all 15 feedbacks."""
    muscle = [1.0 - settings[p.name].beta if p.name in settings else 1.0 for p in PATHWAYS if p.muscle_sensor]
    others = [1.0 - settings[p.name].beta if p.name in settings else 1.0 for p in PATHWAYS if not p.muscle_sensor]
    n_rest = N_FEEDBACKS - len(muscle) - len(others)  # trunk balance x 3, knee over-extension: pure feedback
    return {"muscle": sum(muscle) / len(muscle), "all": (sum(muscle) + sum(others) + n_rest) / N_FEEDBACKS}


KIND_OF_CODE = {code: kind for kind, code in TYPE_CODE.items()}


def mixing_lines(values: Mapping[str, Any], names: Iterable[str]) -> list[str]:
    """One line "  <pathway>: <kind>, alpha <a>" per named pathway of FMU parameters (for a parameter file header)."""
    return [f"  {name}: {KIND_OF_CODE[int(values.get(f'cpg.{name}.type', 0))]}, "
            f"alpha {float(values.get(f'cpg.{name}.alpha', 1.0)):.3f}" for name in names]
