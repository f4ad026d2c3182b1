"""LeRobot imports this package by its distribution's name: it registers VAL's robot types
(`val_sim_sawyer`, `val_sawyer`), so `lerobot-record --robot.type=val_sim_sawyer ...` needs no
`--robot.discover_packages_path`."""

import val_lerobot.robots  # noqa: F401
