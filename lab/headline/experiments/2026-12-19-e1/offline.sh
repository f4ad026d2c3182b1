#!/bin/bash
# E1: GCBC (beta 1e6) with critics trained beside it, 10k then 20k updates, on the 2026-12-19 prior and VQ-VAE.
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
M=runs/hl19/models
SEED=${SEED:-0}
D=runs/e1/critic-seed$SEED
ARGS=(threads=1 checkpoint_every=500 recipe=offline_only seed=$SEED data.root=$M/val/prior
      represent.path=$M/vqvae/represent/model afford.model=none offline.epsilon_scale=1.0 offline.batch_size=1024
      offline.policy.beta=1e6 offline.relabel.keep=0.2 offline.relabel.future=0.8 offline.relabel.affordance=0 skip=online,evaluate)
date -u +"start %T"
.venv/bin/val-train "${ARGS[@]}" run_dir=$D offline.steps=10000 || exit 1
date -u +"10k %T"
cp -r $D ${D}-10k
.venv/bin/val-train "${ARGS[@]}" run_dir=$D offline.steps=20000 || exit 1
date -u +"20k %T"
