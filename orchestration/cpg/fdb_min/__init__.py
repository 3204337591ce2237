"""3FBL_fdb_min by the paper's procedure (section 2.6; docs/cpg.md): the greedy search over the pathways'
CPG shares (`fdb_min_search`, `reflexwalk cpg fdbmin`) and the test that a candidate still walks the FBL's
gait (`gait_criterion`, issue 17)."""
