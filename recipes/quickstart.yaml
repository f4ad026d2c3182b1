# The README's main job, from nothing to a report in about 15 minutes on 2 CPU cores with native bf16
# (docs/benchmarks.md): the product's recipe at small sizes. Its learner differs from offline_then_online
# in one place: the offline phase clones without critics (about 3.6x cheaper per update, so 7,000 updates
# fit) and practice trains the critics and weights its updates by their advantages. What practice
# changed is the report's first lines.
extends: offline_then_online
data:
  num_episodes: 400
  workers: 2
represent:
  steps: 500
afford:
  steps: 300
offline:
  steps: 7000
  policy:
    critic: false
online:
  env_steps: 1950
  eval_every: 650
  eval_episodes_per_task: 3
  goal_pool: 32
  policy:
    critic: true
evaluate:
  episodes_per_task: 10
  other_scenes: 1
  tasks: [open_drawer, press_button, lift_object]
checkpoint_every: 500
