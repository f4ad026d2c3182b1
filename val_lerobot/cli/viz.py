"""val-viz: look at dataset episodes as a PNG contact sheet and a rerun recording (.rrd)."""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

from val_lerobot.options import run_cli
from val_lerobot.errors import UserError

log = logging.getLogger("val-viz")


@dataclass
class VizConfig:
    root: Path | None = None
    """Dataset folder (a LeRobotDataset v3.0). Default: the LeRobot cache folder of repo_id."""
    repo_id: str | None = None
    """Repo id of a pulled dataset (looked up in the LeRobot cache when root is not given)."""
    episodes: list[int] = field(default_factory=lambda: [0])
    """Episode indices to show, e.g. episodes=0,1,2."""
    out_dir: Path | None = None
    """Where to write contact_sheet.png and episodes.rrd. Default: <root>/../<name>_viz."""
    png: bool = True
    """Write the PNG contact sheet (frames over time with actions and task)."""
    rrd: bool = True
    """Write a rerun recording (.rrd) of the episodes."""
    live: bool = False
    """Also spawn a rerun viewer (needs a display)."""
    max_frames: int = 12
    """Frames per episode on the contact sheet (evenly spaced, first and last included)."""

    def __post_init__(self):
        if self.root is None and self.repo_id is None:
            raise UserError("give root=<dataset folder> or repo_id=<user/name> of a pulled dataset")
        if not self.episodes:
            raise UserError("episodes must name at least one episode index")
        if self.max_frames < 1:
            raise UserError(f"max_frames must be >= 1, got {self.max_frames}")


def visualize(cfg: VizConfig) -> int:
    from lerobot.utils.constants import HF_LEROBOT_HOME

    from val_lerobot.datasets.open import open_dataset
    from val_lerobot.viz.contact_sheet import contact_sheet
    from val_lerobot.viz.episode import load_episode
    from val_lerobot.viz.rerun_log import log_episodes

    root = cfg.root if cfg.root is not None else HF_LEROBOT_HOME / cfg.repo_id
    ds = open_dataset(root, cfg.repo_id)
    out = cfg.out_dir or Path(root).parent / f"{Path(root).name}_viz"
    views = [load_episode(ds, i) for i in cfg.episodes]
    if cfg.png:
        print(f"contact sheet: {contact_sheet(views, out / 'contact_sheet.png', cfg.max_frames)}")
    if cfg.rrd or cfg.live:
        rrd = out / "episodes.rrd" if cfg.rrd else None
        log_episodes(views, f"val_lerobot/{Path(root).name}", rrd_path=rrd, spawn=cfg.live)
        if rrd is not None:
            print(f"rerun recording: {rrd}  (open with: rerun {rrd})")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_cli(VizConfig, visualize, argv, prog="val-viz", description=__doc__ or "")


if __name__ == "__main__":
    raise SystemExit(main())
