# Seconds-scale, for tests: every phase on a handful of episodes, steps and tiny networks.
data:
  num_episodes: 3
  workers: 1
  max_steps: 10
represent:
  steps: 3
  batch_size: 8
  first_channels: 8
  hidden_channels: 16
afford:
  steps: 2
  batch_size: 4
  channels: 16
  num_layers: 3
offline:
  steps: 4
  batch_size: 64
online:
  eval_every: 6
  eval_episodes_per_task: 1
  env_steps: 12
  episode_steps: 6
  goal_pool: 2
  scene_seeds: [1000000]
evaluate:
  episodes_per_task: 1
  other_scenes: 1
  episode_steps: 6
checkpoint_every: 2
