# The control for practice: offline_then_online with practice episodes run but never learned from. The
# online phase makes the same number of updates, by the same rule (AWAC weights at online.policy.beta),
# on the prior data alone, so "practice helped" can be told from "more training helped".
extends: offline_then_online
online:
  learn_from_practice: false
