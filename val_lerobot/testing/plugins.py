"""Make LeRobot's third-party plugin discovery see the repository's plugin distributions in a test.

LeRobot imports every installed distribution whose name starts with `lerobot_policy_` (and robot,
teleoperator, camera), by that name. The README's install command installs `plugins/*`; where they are
not installed (a development checkout run from its source tree) `discovery_pythonpath` writes the
distributions' metadata into a folder and returns the PYTHONPATH entries under which
`importlib.metadata` finds them and `import lerobot_policy_val` works: the same lookup, no shortcut.
"""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

PLUGINS = ("lerobot_policy_val", "lerobot_robot_val", "lerobot_teleoperator_val")
"""The plugin distributions under plugins/ in the repository."""


def discovery_pythonpath(folder: Path, repo_root: Path) -> list[str]:
    """PYTHONPATH entries that make the plugin distributions discoverable ([] where they are installed)."""
    missing = []
    for name in PLUGINS:
        try:
            importlib.metadata.distribution(name)
        except importlib.metadata.PackageNotFoundError:
            missing.append(name)
    if not missing:
        return []
    folder = Path(folder)
    for name in missing:
        info = folder / f"{name}-0.1.0.dist-info"
        info.mkdir(parents=True, exist_ok=True)
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1.0\n")
    return [str(folder), *(str(Path(repo_root) / "plugins" / name) for name in missing)]
