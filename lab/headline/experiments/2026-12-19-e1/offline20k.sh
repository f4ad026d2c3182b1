#!/bin/bash
# E1 for another seed: straight to 20k updates (GCBC with critics trained beside), then both practice arms.
HERE=$(cd "$(dirname "$0")" && pwd)
cd "$(git -C "$HERE" rev-parse --show-toplevel)"
M=runs/hl19/models
SEED=${SEED:?}
D=runs/e1/critic-seed$SEED
.venv/bin/val-train threads=1 checkpoint_every=500 recipe=offline_only seed=$SEED data.root=$M/val/prior \
  represent.path=$M/vqvae/represent/model afford.model=none offline.epsilon_scale=1.0 offline.batch_size=1024 \
  offline.policy.beta=1e6 offline.relabel.keep=0.2 offline.relabel.future=0.8 offline.relabel.affordance=0 skip=online,evaluate \
  run_dir=$D offline.steps=20000 || exit 1
date -u +"20k %T"
ARM=beta3 SEED=$SEED "$HERE"/online.sh && ARM=gcbc SEED=$SEED "$HERE"/online.sh
date -u +"online %T"
