#!/bin/bash
# Is CCRIG's collapse on the 4k prior bf16 training? The eighth session's CVAE and CCRIG offline commands
# (run.py's model and offline jobs) with the CVAE trained in fp32 (represent.bf16=false), then the same
# start_sweep as its bf16 twin (start-sweep-2026-12-19-ccrig-bf16-auto.json: 12/50).
# threads=2 (a runtime setting): both cores, when it runs alone.
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
P=$PWD/runs/hl19/models/val/prior; D=$PWD/runs/ccfp32
date -u +"start %T"
.venv/bin/val-train threads=2 checkpoint_every=500 recipe=offline_then_online skip=offline,online,evaluate data.root=$P \
  run_dir=$D/ccrig represent.model=ccvae afford.model=ccvae represent.steps=2000 represent.bf16=false || exit 1
date -u +"cvae %T"
.venv/bin/val-train threads=2 checkpoint_every=500 recipe=offline_only run_dir=$D/offline-ccrig-seed0 seed=0 data.root=$P \
  represent.model=ccvae represent.path=$D/ccrig/represent/model afford.model=ccvae offline.epsilon_scale=1.0 \
  offline.batch_size=1024 offline.steps=5000 offline.policy.beta=1e6 offline.policy.critic=false offline.relabel.keep=0.2 offline.relabel.future=0.8 \
  offline.relabel.affordance=0.0 skip=online,evaluate || exit 1
date -u +"offline %T"
.venv/bin/python lab/headline/start_sweep.py --cvae $D/ccrig/represent/model \
  --policy ccrig5k_fp32cvae=$D/offline-ccrig-seed0/offline/model --task open_drawer --scenes 1000002 --noises 0.03 \
  --episodes 50 --stop-at-goal 1 --seed 0 --json lab/headline/results/start-sweep-2026-12-19-ccrig-fp32-cvae.json
date -u +"end %T"
