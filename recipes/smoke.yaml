# Seconds-scale, for tests: every phase on a handful of episodes and steps.
data:
  num_episodes: 4
  workers: 1
  max_steps: 12
represent:
  steps: 4
  batch_size: 8
afford:
  steps: 2
  batch_size: 4
offline:
  steps: 4
  batch_size: 32
online:
  env_steps: 16
  episode_steps: 8
  goal_pool: 4
  scene_seeds: [1000000]
evaluate:
  episodes_per_task: 1
  other_scenes: 1
  episode_steps: 8
checkpoint_every: 2
