#!/bin/sh
# Run (or continue) the given seeds of the family one after the other on one worker, each followed by its
# selection and validation (finish.sh); one queue per core:
#   nohup studies/optimize/paper_fbl/run_queue.sh 03 05 07 09 > /tmp/queue_a.log 2>&1 &
#   nohup studies/optimize/paper_fbl/run_queue.sh 04 06 08 10 > /tmp/queue_b.log 2>&1 &
# A seed with a checkpoint continues exactly (--resume), one without starts cleanly. A SIGTERM to this script's
# process group stops the running seed after its last complete generation is checkpointed. Afterwards
# `.venv/bin/python studies/optimize/paper_fbl/ship.py --update-committed` writes params/fbl_paper/ from every
# finished seed. This script and finish.sh continue the committed run folders of this study on purpose (the
# study's record); nothing else under params/ or studies/ is written.
set -e
cd "$(dirname "$0")/../../.."
for seed in "$@"; do
    out="studies/optimize/paper_fbl/seed$seed"
    resume=""
    if [ -f "$out/checkpoint.json" ]; then resume="--resume"; fi
    .venv/bin/reflexwalk optimize "studies/optimize/paper_fbl/seed$seed.toml" --out "$out" --workers 1 $resume
    studies/optimize/paper_fbl/finish.sh "$seed"
done
