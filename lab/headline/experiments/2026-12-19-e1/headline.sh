#!/bin/bash
# The headline with E1's learner (2026-12-19, ninth session): critics trained 20k updates offline beside the
# cloned policy (beta 1e6), AWAC-weighted practice (online.policy.beta 3); the 2026-12-19 table's prior and models.
# METHODS=val|ccrig|scratch runs a part (one slot each); without it, every part and the table.
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
date -u +"start %FT%TZ ${METHODS:-all}"
.venv/bin/python benchmarks/headline/run.py --out-dir runs/hl20 --reuse runs/hl19/models \
  --offline-steps 20000 --online-steps 1500 --eval-episodes 50 --curve-episodes 10 --curve-points 4 \
  --epsilon-scale 1.0 --offline-beta 1e6 --online-beta 3 --online-fraction 0 --exploration-scale 0.3 --relabel 0.2,0.8,0 \
  --stop-at-goal 1 --practice-stop-at-goal 1 --start-noise 0.03 --missed-goals hindsight \
  --tasks open_drawer,press_button,lift_object --seeds 0,1,2 --jobs ${JOBS:-2} ${METHODS:+--methods $METHODS} \
  --json benchmarks/headline/results/headline-2026-12-19-critics.json
rc=$?
date -u +"end %FT%TZ rc=$rc"
