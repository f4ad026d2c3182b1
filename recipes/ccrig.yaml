# CCRIG (Nair et al. 2019), the paper's main baseline, in VAL's pipeline: the context-conditioned
# VAE is the representation *and* the goal sampler (goals from its prior given the scene's first
# image); offline AWAC, online practice and evaluation exactly as offline_then_online. The latent is
# (mu of q(z | x_t, x_0), c(x_0)), 32-d; eps is calibrated to it as to the VQ-VAE's (offline.epsilon_scale).
# The CVAE trains in fp32 (represent.bf16's default for it).
extends: offline_then_online
represent:
  model: ccvae
afford:
  model: ccvae
