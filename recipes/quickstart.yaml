# The README's main job: the whole pipeline on the built-in simulator, small enough for at most
# 15 minutes on 2 CPU cores without native bf16 (about 6 on one with it). Success rates at this
# budget are far below the paper's; the offline_then_online recipe is the real run.
data:
  num_episodes: 200
  workers: 2
represent:
  steps: 500
afford:
  steps: 120  # 150 took 15.5 min in all on an AVX2-only CPU (docs/benchmarks.md)
offline:
  steps: 1500
online:
  eval_every: 325
  eval_episodes_per_task: 3
  env_steps: 650
  scene_seeds: [1000000]
  goal_pool: 32
evaluate:
  episodes_per_task: 10
  other_scenes: 2
checkpoint_every: 250
