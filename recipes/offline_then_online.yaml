# VAL as in the paper (Algorithm 1), at the paper's sizes: 1,000 play trajectories (paper: 8,000),
# VQ-VAE and PixelCNN on them, 25k offline AWAC updates, then online practice in a held-out scene.
# Online budget: see docs/benchmarks.md for what this 2-core machine affords (paper: up to 150k).
data:
  num_episodes: 1000
represent:
  steps: 10000
afford:
  steps: 10000
offline:
  steps: 25000
online:
  env_steps: 10000
  scene_seeds: [1000000]
evaluate:
  episodes_per_task: 50
  other_scenes: 5
