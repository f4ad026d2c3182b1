#!/bin/bash
# Offline success of a mean-action ensemble of the three seeds' 20k-update policies, in E1's six drawer scenes.
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
.venv/bin/python lab/headline/start_sweep.py --vqvae runs/hl19/models/vqvae/represent/model \
  --policy seeds012=runs/e1/critic-seed0/offline/model+runs/e1/critic-seed1/offline/model+runs/e1/critic-seed2/offline/model \
  --task open_drawer --scenes 1000002,1000003,1000004,1000006,1000008,1000009 --noises 0.03 --episodes 50 --stop-at-goal 1 --seed 0 \
  --json lab/headline/results/start-sweep-2026-12-19-ensemble-seed0.json
# Its members alone, on the same (seed-0) goals and starts.
.venv/bin/python lab/headline/start_sweep.py --vqvae runs/hl19/models/vqvae/represent/model \
  --policy seed0=runs/e1/critic-seed0/offline/model --policy seed1=runs/e1/critic-seed1/offline/model \
  --policy seed2=runs/e1/critic-seed2/offline/model \
  --task open_drawer --scenes 1000002,1000003,1000004,1000006,1000008,1000009 --noises 0.03 --episodes 50 --stop-at-goal 1 --seed 0 \
  --json lab/headline/results/start-sweep-2026-12-19-ensemble-members-seed0.json
