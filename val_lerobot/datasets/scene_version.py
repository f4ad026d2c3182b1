"""Which version of the simulated scene a dataset was collected in, and the check that refuses mixing.

`val-collect` records `sim/scene.py: SCENE_VERSION` in its manifest (meta/val_collect.json, pushed
to the Hub with the dataset). A manifest without the key was written before versions were recorded,
in scene version 1. A dataset without a manifest (recorded with val-record, or made elsewhere)
has no known scene version and is not checked.
"""

from __future__ import annotations

import json
from pathlib import Path

from val_lerobot.errors import UserError

MANIFEST = "meta/val_collect.json"
"""val-collect's manifest, relative to the dataset root."""
VERSION_KEY = "scene_version"
"""Key of the scene version among the manifest's options."""
UNRECORDED_VERSION = 1
"""The version of a val-collect dataset whose manifest predates the key."""


def dataset_scene_version(root: str | Path) -> int | None:
    """The scene version a dataset was collected in; None when unknown (no val-collect manifest)."""
    path = Path(root) / MANIFEST
    if not path.is_file():
        return None
    try:
        manifest = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise UserError(f"{path} is not valid JSON ({e}); collect the dataset again") from e
    return int(manifest.get("options", {}).get(VERSION_KEY) or UNRECORDED_VERSION)


def check_scene_version(root: str | Path) -> None:
    """UserError (one line, naming both versions) if the dataset at `root` was collected in another version
    of the simulated scene than the one this code builds."""
    from val_lerobot.sim.scene import SCENE_VERSION

    version = dataset_scene_version(root)
    if version is not None and version != SCENE_VERSION:
        raise UserError(f"the prior dataset at {root} was collected in scene version {version}, but this val_lerobot "
                        f"simulates scene version {SCENE_VERSION}: collect it again (val-collect, or leave data.root "
                        "unset so the recipe collects) rather than mixing scenes")
