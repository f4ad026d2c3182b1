#!/bin/bash
# E1's prior-only control (the 20k policy trained on to 21.5k on the prior alone) in more drawer scenes.
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
SEED=${SEED:?}; SCENES=${SCENES:-1000003,1000006,1000008,1000009}; TAG=${TAG:-more}
.venv/bin/python lab/headline/start_sweep.py --vqvae runs/hl19/models/vqvae/represent/model \
  --policy cont21500=runs/e1/cont21500-seed$SEED/offline/model --task open_drawer --scenes $SCENES \
  --noises 0.03 --episodes 50 --stop-at-goal 1 --seed $SEED \
  --json lab/headline/results/start-sweep-2026-12-19-continued-$TAG-seed$SEED.json
