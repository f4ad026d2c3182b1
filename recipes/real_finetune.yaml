# VAL on a real robot, the paper's regime (section V-B): prior data teleoperated on the robot
# (`val-record`), VQ-VAE + PixelCNN + 25k offline AWAC updates on it, then one "epoch" of online
# practice in the new scene = 10 trials of 65 steps at 5 Hz (~2 minutes of robot time, plus the
# resets), then evaluation on goal images captured on the robot, judged by the operator.
#   val-train recipe=real_finetune data.root=data/sawyer_prior evaluate.goal_images=data/sawyer_goals \
#       robot.host=ROBOT_WORKSTATION robot.cameras='{front: {type: opencv, index_or_path: 0}}'
# The robot section is passed to the val_sawyer driver (or any LeRobot robot with robot.type=...).
env: real
robot:
  type: val_sawyer
real:
  reset: prompt
  scene_seed: 0
represent:
  steps: 10000
afford:
  steps: 10000
offline:
  steps: 25000
online:
  env_steps: 650
  episode_steps: 65
  goal_pool: 256
evaluate:
  episode_steps: 65
  repeats: 1
