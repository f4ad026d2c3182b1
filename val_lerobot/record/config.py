"""Options of val-record: dataset, episodes, scenes, live view, goal images."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from val_lerobot.constants import CONTROL_HZ
from val_lerobot.errors import ArgsError


@dataclass
class RobotChoice:
    """A LeRobot robot chosen by its registered type; its own options go as robot.<option>=value."""

    type: str = "val_sim_sawyer"
    """Registered RobotConfig type: val_sim_sawyer (the simulator) or any installed LeRobot robot
    (so101_follower, koch_follower, ...). Its options follow as robot.<key>=value, e.g.
    robot.scene_seed=3, robot.image_size=48 for val_sim_sawyer."""


@dataclass
class TeleopChoice:
    """A LeRobot teleoperator chosen by its registered type; its options go as teleop.<option>=value."""

    type: str = "val_scripted"
    """Registered TeleoperatorConfig type: val_scripted, val_keyboard, val_spacemouse, val_gamepad,
    or any installed LeRobot teleoperator. Its options follow as teleop.<key>=value, e.g.
    teleop.policy=play (val_scripted), teleop.deadzone=0.1 (val_spacemouse)."""


@dataclass
class DatasetOptions:
    root: Path = Path("data/recorded")
    """Folder of the LeRobotDataset v3.0 to create (or to append to with resume=true)."""
    num_episodes: int = 2
    """Episodes to record in this run of val-record (re-recorded ones do not count twice)."""
    fps: int = CONTROL_HZ
    """Control and recording rate in frames per second."""
    episode_time_s: float = 15.0
    """Longest episode in seconds (end one earlier with the episode key)."""
    reset_time_s: float = 0.0
    """Seconds between episodes in which the teleoperator moves the robot without recording
    (to reset a real scene by hand); the simulator resets itself instantly."""
    task: str | None = None
    """Task string stored with every frame of the episodes; None = the scripted policy's label
    ("play", "expert:<task>") or "teleop"."""
    video: bool = False
    """Store camera frames as mp4 video (lossy) instead of PNG images in the parquet files."""


@dataclass
class SceneOptions:
    seed: int | None = None
    """Scene seed of the first episode this run records; None = the robot's robot.scene_seed (or, when
    resuming, the seed after the dataset's last recorded one)."""
    new_per_episode: bool = True
    """Each episode in a new scene (seed, seed+1, ...); false = every episode in the same scene."""


@dataclass
class ViewOptions:
    mode: Literal["auto", "live", "save", "off"] = "auto"
    """Live view with rerun: live = a viewer window, save = an .rrd file, auto = live when a display
    is available ($DISPLAY or $WAYLAND_DISPLAY), else save."""
    path: Path | None = None
    """Where mode=save writes the recording; None = <dataset root>.rrd next to the dataset."""


@dataclass
class RecordConfig:
    robot: RobotChoice = field(default_factory=RobotChoice)
    """The robot (type and options)."""
    teleop: TeleopChoice = field(default_factory=TeleopChoice)
    """The teleoperator (type and options)."""
    dataset: DatasetOptions = field(default_factory=DatasetOptions)
    scene: SceneOptions = field(default_factory=SceneOptions)
    view: ViewOptions = field(default_factory=ViewOptions)
    resume: bool = False
    """Append to the existing dataset at dataset.root (features, fps and robot type must match)."""
    keys: bool = True
    """Read episode-control keys (Enter = end episode, Backspace = re-record, q = stop) from the
    terminal when the teleoperator is not the keyboard itself and stdin is a terminal."""
    goal_image: bool = False
    """Save each episode's last frame as goals/episode_<index>.png plus its state (.json) in the dataset
    folder: a goal image for evaluation (e.g. on the real robot later)."""
    progress: bool = True
    """Show a progress line per episode."""
    realtime: bool = False
    """Run the control loop under the real-time scheduler (Linux SCHED_FIFO; needs root or
    CAP_SYS_NICE) so that other busy processes cannot delay its ticks; falls back with a warning."""

    def __post_init__(self) -> None:
        d = self.dataset
        if d.num_episodes < 1:
            raise ArgsError(f"dataset.num_episodes must be >= 1, got {d.num_episodes}")
        if not 1 <= d.fps <= 1000:
            raise ArgsError(f"dataset.fps must be in 1..1000, got {d.fps}")
        if d.episode_time_s <= 0:
            raise ArgsError(f"dataset.episode_time_s must be > 0, got {d.episode_time_s}")
        if d.reset_time_s < 0:
            raise ArgsError(f"dataset.reset_time_s must be >= 0, got {d.reset_time_s}")
        if d.task is not None and not d.task.strip():
            raise ArgsError("dataset.task must not be empty")
        if not self.robot.type or not self.teleop.type:
            raise ArgsError("robot.type and teleop.type are required")
        if self.scene.seed is not None and self.scene.seed < 0:
            raise ArgsError(f"scene.seed must be >= 0, got {self.scene.seed}")
