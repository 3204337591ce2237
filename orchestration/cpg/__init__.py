"""3FBL: CPG feedback predictors on top of the FBL reflex walker (Dzeladini et al. 2014; docs/cpg.md).

`pathways` names the CPG pathways and their synchronisation events, `extraction` learns the CPG shapes
from a recorded FBL trace (eq. 13), `models` writes the five Table 3 parameter files, `passive` runs the
section 3.2.1 check, `schedule` is the supraspinal input schedule, `studies` the Dask sweeps.
"""
