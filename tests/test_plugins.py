"""LeRobot's third-party discovery finds the plugin distributions (plugins/), and `import val_lerobot`
registers the gymnasium ids cheaply."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

DISCOVER = """
import sys
from lerobot.utils.import_utils import register_third_party_plugins
assert "val_lerobot" not in sys.modules
register_third_party_plugins()  # what every LeRobot CLI calls before parsing
from lerobot.configs.policies import PreTrainedConfig
from lerobot.envs.configs import EnvConfig
from lerobot.robots import RobotConfig
from lerobot.teleoperators.config import TeleoperatorConfig
for registry, names in ((PreTrainedConfig, {"val_vqvae", "val_pixelcnn", "val_ccvae", "val_awac"}),
                        (EnvConfig, {"val_sawyer"}), (RobotConfig, {"val_sim_sawyer", "val_sawyer"}),
                        (TeleoperatorConfig, {"val_scripted", "val_keyboard", "val_spacemouse", "val_gamepad"})):
    missing = names - set(registry.get_known_choices())
    assert not missing, (registry.__name__, missing)
print("DISCOVERED")
"""


def test_lerobot_discovers_every_plugin_type_by_distribution_name(tmp_path):
    from val_lerobot.testing.plugins import discovery_pythonpath

    path = [str(REPO), *discovery_pythonpath(tmp_path, REPO), os.environ.get("PYTHONPATH", "")]
    r = subprocess.run([sys.executable, "-c", DISCOVER], env={**os.environ, "PYTHONPATH": os.pathsep.join(p for p in path if p)},
                       capture_output=True, text=True, timeout=240, cwd=tmp_path)
    assert r.returncode == 0 and "DISCOVERED" in r.stdout, r.stdout[-2000:] + r.stderr[-3000:]


def test_import_val_lerobot_registers_the_gym_ids_without_mujoco_or_torch(tmp_path):
    code = ("import sys, gymnasium, val_lerobot\n"
            "assert {'val_lerobot/SawyerAffordance-v0', 'val_lerobot/SawyerGoal-v0'} <= set(gymnasium.registry)\n"
            "assert 'mujoco' not in sys.modules and 'torch' not in sys.modules, 'heavy imports'\n"
            "print('REGISTERED')")
    r = subprocess.run([sys.executable, "-c", code], env={**os.environ, "PYTHONPATH": str(REPO)}, capture_output=True,
                       text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 0 and "REGISTERED" in r.stdout, r.stderr[-2000:]
