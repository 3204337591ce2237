"""Figures of the optimization: a run's convergence plot (`convergence_plot`, the run folder's convergence.png)
and the human-likeness figures of parameter sets side by side (`gait_figures`, params/README.md)."""
