"""3FBL: CPG feedback predictors on top of the FBL reflex walker (Dzeladini et al. 2014; docs/cpg.md).

`pathways` names the CPG pathways and their synchronisation events, `extraction` learns the CPG shapes
from a recorded FBL trace (eq. 13), `models` and `model_files` write the five Table 3 parameter files,
`passive` runs the section 3.2.1 check, `runs` walks a scenario with a 3FBL parameter set, `studies` the
Dask sweeps, `cli` the `reflexwalk cpg` commands. Two concepts have their own subpackage:
- `fdb_min/`: the paper's fdb_min procedure rerun (`fdb_min_search`) and its gait acceptance test
  (`gait_criterion`);
- `speed/`: the speed commanded by omega and mu: the measured speed map (`speed_map`), the speed transition
  (`transition`), the modulability optimization's model (`speed_model`), a speed study's CONFIG moved onto a
  model rebuilt on another FBL base (`rebase`) and the push-off analysis (`push_off`).
The rebuild of every model and study on another FBL base (`cpg models --base FILE`, ...): studies/cpg_rebuild.
"""
