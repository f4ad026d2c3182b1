"""Phase 0: find, pull or collect the prior dataset."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from val_lerobot.datasets.scene_version import check_scene_version
from val_lerobot.errors import UserError
from val_lerobot.recipes.run import Run
from val_lerobot.recipes.phases.common import Artifacts

log = logging.getLogger(__name__)


def phase_collect(run: Run, art: Artifacts) -> dict[str, Any]:
    """Find, pull or collect the prior dataset."""
    d = run.cfg.data
    root = Path(d.root) if d.root is not None else run.dir / "prior"
    if (root / "meta" / "info.json").is_file() and (root / "meta" / "episodes").is_dir():
        log.info("prior data: using the dataset at %s", root)
    elif d.repo_id is not None:
        from val_lerobot.datasets.hub import PullConfig, pull_dataset

        log.info("prior data: pulling %s into %s", d.repo_id, root)
        pull_dataset(PullConfig(repo_id=d.repo_id, root=root))
    elif d.root is not None:
        raise UserError(f"data.root={root} holds no LeRobot dataset (meta/info.json missing)")
    else:
        from val_lerobot.datasets.collect import CollectConfig, collect

        log.info("prior data: collecting %d play episodes into %s", d.num_episodes, root)
        collect(
            CollectConfig(
                num_episodes=d.num_episodes,
                split="train",
                seed=run.cfg.seed,
                max_steps=d.max_steps,
                policy=d.policy,
                repo_id=f"local/{run.cfg.name}_prior",
                root=root,
                workers=d.workers,
                image_size=d.image_size,
            )
        )
    if run.cfg.env == "sim":
        check_scene_version(root)
    art.prior_root = root
    return {"root": str(root)}
