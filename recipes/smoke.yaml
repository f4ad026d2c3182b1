# Seconds, for tests: the collect -> represent -> afford chain on a handful of episodes.
data:
  num_episodes: 4
  workers: 1
  max_steps: 12
represent:
  steps: 4
  batch_size: 8
afford:
  steps: 4
  batch_size: 8
checkpoint_every: 2
skip: [offline, online, evaluate]
