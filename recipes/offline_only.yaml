# Baseline: VAL without online practice (the "offline" column of the results): the offline_then_online
# recipe, stopped after its offline phase.
extends: offline_then_online
skip: [online]
