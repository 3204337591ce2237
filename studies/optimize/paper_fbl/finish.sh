#!/bin/sh
# After a seed's 40 generations: its final selection and its validation, into its run folder (committed).
#   studies/optimize/paper_fbl/finish.sh 03 [04 ...]
# 1. reselect: the 5 fittest distinct candidates walk 60 s on the selection terrains 101-103, the worst counts
#    -> seedNN/solution.toml;
# 2. validate: that solution walks 60 s on flat ground and on the 20 fresh slope terrains 1001-1020, which neither
#    the optimization nor the selection used -> seedNN/validation.jsonl (a restart skips the walks already there).
# Then `.venv/bin/python studies/optimize/paper_fbl/ship.py --update-committed` writes params/fbl_paper/ from every
# finished seed (without the option, runs/fbl_paper/).
set -e
cd "$(dirname "$0")/../../.."
for seed in "$@"; do
    run="studies/optimize/paper_fbl/seed$seed"
    if [ ! -f "$run/solution.toml" ]; then
        .venv/bin/python -m reflexwalk.optimize.selection.reselect "studies/optimize/paper_fbl/seed$seed.toml" \
            "$run" --out "$run/solution.toml" --workers 1
    fi
    .venv/bin/python -m reflexwalk.optimize.selection.validate "$run/solution.toml" --seeds 1001-1020 \
        --duration 60 --workers 1 --jsonl "$run/validation.jsonl"
done
