# VAL, the product's recipe: the whole pipeline at the settings that measured best on 2 CPU cores
# (docs/findings.md). 4,000 play trajectories, a VQ-VAE (2,000 updates), a small PixelCNN conditioned
# per position and trained at ten times the paper's learning rate; the policy cloned offline (AWAC at
# beta 1e6) beside twin critics trained 20,000 updates, then practice in a new scene on goals the
# PixelCNN imagines there, weighted by AWAC's advantages (beta 3) with less exploration noise, each
# practice episode ending at the agent's own stop within eps of its goal and starting the hand near
# home; eps calibrated to the latent. The paper's own settings are recipes/paper.yaml.
data:
  num_episodes: 4000
represent:
  steps: 2000
afford:
  steps: 1000
  lr: 3.0e-3  # the paper's 3e-4 covers 0.14 of the afforded tasks at 1,000 updates, 3e-3 covers 0.47 (docs/findings.md)
  channels: 64
  num_layers: 10
  conditioning: spatial
  batch_size: 64
offline:
  steps: 20000
  epsilon_scale: 1.0
  policy:
    beta: 1000000.0
    critic: true  # practice weights by the critics (online.policy.beta); false clones ~3.6x cheaper without them
  relabel:
    keep: 0.2
    future: 0.8
    affordance: 0.0
online:
  env_steps: 1500
  scene_seeds: [1000000]
  updates_per_env_step: 1.0  # the paper's; 0.25 is 2.5x faster and learns less (docs/findings.md)
  policy:
    beta: 3.0
    exploration_scale: 0.3
  stop_at_goal: 1.0
  missed_goals: hindsight
  eval_every: 375
  eval_episodes_per_task: 10
evaluate:
  episodes_per_task: 50
  other_scenes: 5
  stop_at_goal: 1.0
sim:
  start_noise: 0.03
