#!/bin/bash
# E1 practice: the headline's VAL practice (drawer scene 1000002) from the 20k-update policy with critics.
# ARM=gcbc: the headline's rule (no advantage weights); ARM=beta<B>: online.policy.beta=B (AWAC weights from the critics).
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
M=runs/hl19/models
SEED=${SEED:-0}; ARM=${ARM:-gcbc}; SCENE=${SCENE:-1000002}; POL=${POL:-runs/e1/critic-seed$SEED/offline/model}
EXTRA=()
case $ARM in beta*) EXTRA=(online.policy.beta=${ARM#beta});; esac
.venv/bin/val-train threads=1 checkpoint_every=500 recipe=offline_then_online data.root=$M/val/prior \
  represent.path=$M/vqvae/represent/model afford.path=$M/vqvae/afford/model offline.epsilon_scale=1.0 \
  offline.path=$POL run_dir=runs/e1/online/$ARM-seed$SEED$([ $SCENE = 1000002 ] || echo -$SCENE) seed=$SEED "online.scene_seeds=[$SCENE]" \
  online.env_steps=1500 online.eval_every=375 online.eval_episodes_per_task=10 "evaluate.tasks=[open_drawer]" \
  evaluate.episodes_per_task=50 evaluate.other_scenes=0 evaluate.goal_frame=at_object offline.batch_size=1024 \
  offline.policy.beta=1e6 offline.relabel.keep=0.2 offline.relabel.future=0.8 offline.relabel.affordance=0 online.policy.exploration_scale=0.3 \
  evaluate.stop_at_goal=1.0 online.stop_at_goal=1.0 sim.start_noise=0.03 online.missed_goals=hindsight "${EXTRA[@]}"
