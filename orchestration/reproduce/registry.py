"""Every reproducible result of the seed paper, in the paper's order, with the study command it fronts."""

from __future__ import annotations

from . import cpg_results, fbl_results
from .core import Result

RESULTS: tuple[Result, ...] = (
    Result("fig4", "CoT of the optimized FBL solutions", "Figure 4, section 3.1.1",
           "studies/optimize/paper_fbl/run_queue.sh, finish.sh, ship.py (committed: params/fbl_paper/sol*.toml)",
           fbl_results.fig4),
    Result("golden", "golden ratios GR0, GR1, GR2 of the optimized FBL solutions", "section 3.1.2",
           "reflexwalk run scenarios/walk_flat.toml --params params/<solution>.toml (summary gr0, gr1, gr2)",
           fbl_results.golden),
    Result("fig5", "joint angle and torque correlations with human data, muscle activity",
           "Figure 5, sections 2.3, 3.1.3",
           "reflexwalk run scenarios/walk_flat.toml --params params/<solution>.toml", fbl_results.fig5),
    Result("table3", "3FBL models (Table 3), feedback activity and the passive check",
           "Table 3, sections 2.6, 3.2.1",
           "reflexwalk cpg passive; reflexwalk cpg fdbmin", cpg_results.table3),
    Result("table4", "feedback sensitivity FDB_sen (osc replacement sweep)", "Table 4, section 3.2.2",
           "reflexwalk cpg replacement", cpg_results.table4, heavy=True),
    Result("fig6", "alpha sweeps with cst and osc predictors", "Figure 6, sections 3.2.3, 4.2.1",
           "reflexwalk cpg alpha", cpg_results.fig6, heavy=True),
    Result("fig7", "3FBL_fdb_min against FBL", "Figure 7, section 3.3.1",
           "reflexwalk run scenarios/walk_flat.toml --params params/3fbl_fdb_min.toml", cpg_results.fig7),
    Result("pushes", "push recovery of FBL and 3FBL_fdb_min", "section 3.3.1",
           "reflexwalk robustness; reflexwalk robustness --scenario studies/robustness_fdb_min/walk_flat_fdb_min.toml",
           cpg_results.pushes, heavy=True),
    Result("fig8", "omega x mu maps of hipA, hipB, biArt, ankle", "Figure 8, section 3.3.2",
           "reflexwalk cpg grid MODEL", cpg_results.fig8, heavy=True),
    Result("transition", "speed transition by omega", "sections 4.2.1, 5",
           "reflexwalk cpg transition", cpg_results.transition),
    Result("synergies", "4 NMF synergies rebuild all feedback pathways", "section 4 (discussion)",
           "reflexwalk reproduce synergies", fbl_results.synergies),
)
BY_NAME = {r.name: r for r in RESULTS}
