"""After an optimization: pick the final parameter set on selection terrains (`reselect`) and validate
parameter sets on terrains no run saw (`validate`); docs/optimize.md, "Final selection and validation"."""
