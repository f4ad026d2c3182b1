# Baseline: online practice from scratch: the same representation and affordance goals, but no
# offline pretraining and no prior data in the replay buffer.
data:
  num_episodes: 1000
represent:
  steps: 10000
afford:
  steps: 10000
skip: [offline]
online:
  env_steps: 10000
  scene_seeds: [1000000]
  prior_in_buffer: false
evaluate:
  episodes_per_task: 50
  other_scenes: 5
