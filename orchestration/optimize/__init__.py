"""Gait optimization (paper section 2.3): staged fitness, PSO / CMA-ES, Dask evaluation."""
