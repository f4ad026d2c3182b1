# Baseline: VAL without online practice (the "offline" column of the results).
data:
  num_episodes: 1000
represent:
  steps: 10000
afford:
  steps: 10000
offline:
  steps: 25000
skip: [online]
evaluate:
  episodes_per_task: 50
  other_scenes: 5
