# VAL at the paper's learner settings on offline_then_online's data and model sizes (the ablation of the
# measured best): AWAC's temperature beta 0.3 offline and online, relabelled goals keep 20% / future 40% /
# affordance samples 40%, the paper's stochastic exploration, practice episodes that run to the horizon
# and missed goals kept with their goal.
extends: offline_then_online
offline:
  policy:
    beta: 0.3
  relabel:
    keep: 0.2
    future: 0.4
    affordance: 0.4
online:
  policy:
    beta: 0.3
    exploration_scale: 1.0
  stop_at_goal: 0.0
  missed_goals: keep
