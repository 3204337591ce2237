"""Gait optimization (paper section 2.3): staged fitness, PSO / CMA-ES, Dask evaluation.

The loop is in this package: `config` (the CONFIG file), `algorithms` (PSO / CMA-ES), `fitness` (the staged
fitness), `evaluation` and `dask_pool` (one candidate on one terrain, on Dask), `run` and `run_folder` (the
loop, checkpoint and resume), `cli` (`reflexwalk optimize`); beside it the evaluators a CONFIG names by
"module:function" (`simulation_evaluator`, `modulability`, `synthetic`: they stay here, their names are in
the configs and the run digests). After a run:
- `selection/`: the final candidate chosen on selection terrains (`reselect`) and parameter sets validated on
  terrains no run saw (`validate`);
- `figures/`: the run's convergence plot (`convergence_plot`) and the human-likeness figures of parameter sets
  (`gait_figures`).
"""
