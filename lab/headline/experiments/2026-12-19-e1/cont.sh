#!/bin/bash
# E1's prior-only control for a seed: its 20k-update run, copied, trained on to 21.5k updates on the prior.
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
M=runs/hl19/models; SEED=${SEED:?}; D=runs/e1/cont21500-seed$SEED
[ -d $D ] || cp -r runs/e1/critic-seed$SEED $D
.venv/bin/val-train threads=1 checkpoint_every=500 recipe=offline_only seed=$SEED data.root=$M/val/prior \
  represent.path=$M/vqvae/represent/model afford.model=none offline.epsilon_scale=1.0 offline.batch_size=1024 \
  offline.policy.beta=1e6 offline.relabel.keep=0.2 offline.relabel.future=0.8 offline.relabel.affordance=0 skip=online,evaluate \
  run_dir=$D offline.steps=21500
