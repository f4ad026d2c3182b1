#!/bin/bash
# The headline from nothing (2026-12-20, tenth session): the 2026-12-19 table's learner (critics trained 20k
# updates offline beside the cloned policy, practice at beta 3) and the 2026-12-19 models' sizes (4,000 play
# trajectories, VQ-VAE 2,000 updates, the small spatial PixelCNN, a CVAE trained in fp32 since f189504),
# in one invocation, to measure the whole table's wall time on 2 cores.
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
date -u +"start %FT%TZ"
.venv/bin/python benchmarks/headline/run.py --out-dir runs/hl21 --episodes 4000 --vqvae-steps 2000 \
  --pixelcnn-steps 1000 --pixelcnn-channels 64 --pixelcnn-layers 10 --pixelcnn-conditioning spatial --pixelcnn-batch 64 \
  --ccvae-steps 2000 --offline-steps 20000 --online-steps 1500 --eval-episodes 50 --curve-episodes 10 --curve-points 4 \
  --epsilon-scale 1.0 --offline-beta 1e6 --online-beta 3 --online-fraction 0 --exploration-scale 0.3 --relabel 0.2,0.8,0 \
  --stop-at-goal 1 --practice-stop-at-goal 1 --start-noise 0.03 --missed-goals hindsight \
  --tasks open_drawer,press_button,lift_object --seeds 0,1,2 --jobs 2 \
  --json benchmarks/headline/results/headline-2026-12-20-from-nothing.json
rc=$?
date -u +"end %FT%TZ rc=$rc"
