"""LeRobot imports this package by its distribution's name: it registers VAL's teleoperator types
(`val_scripted`, `val_keyboard`, `val_spacemouse`, `val_gamepad`), so
`lerobot-record --teleop.type=val_scripted ...` needs no `--teleop.discover_packages_path`."""

import val_lerobot.teleoperators  # noqa: F401
