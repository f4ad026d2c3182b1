# CCRIG (Nair et al. 2019), the paper's main baseline, in VAL's pipeline: the context-conditioned
# VAE is the representation *and* the goal sampler (goals from its prior given the scene's first
# image); offline AWAC, online practice and evaluation exactly as offline_then_online.
# The latent is (mu of q(z | x_t, x_0), c(x_0)), 32-d, so the reward threshold is on another scale
# than the VQ-VAE's 720-d latent: offline.reward.epsilon here is a guess, not calibrated (docs/paper_deviations.md).
data:
  num_episodes: 1000
represent:
  model: ccvae
  steps: 10000
afford:
  model: ccvae
offline:
  steps: 25000
  reward:
    epsilon: 1.0
online:
  env_steps: 10000
  scene_seeds: [1000000]
evaluate:
  episodes_per_task: 50
  other_scenes: 5
