# Baseline: online practice from scratch: the same representation and affordance goals as
# offline_then_online, but no offline pretraining and no prior data in the replay buffer.
extends: offline_then_online
skip: [offline]
online:
  prior_in_buffer: false
