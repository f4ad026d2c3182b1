"""Shared fixtures of the scene tests: one rendering env reused across scenes, and a servo helper."""

import numpy as np
import pytest

import val_lerobot.sim  # noqa: F401  (registers the env)


@pytest.fixture(scope="module")
def env():
    """A rendering env (48x48); tests switch scenes with reset(options={"scene_seed": s})."""
    import gymnasium as gym

    from val_lerobot.constants import GYM_ENV_ID

    e = gym.make(GYM_ENV_ID, scene_seed=0)
    yield e.unwrapped
    e.close()


@pytest.fixture(scope="module")
def blind_env():
    """A non-rendering env for physics-only checks (faster)."""
    from val_lerobot.sim.env import SawyerAffordanceEnv

    e = SawyerAffordanceEnv(scene_seed=0, render=False)
    yield e
    e.close()


def _servo(env, target_fn, grip: float, steps: int, tol: float = 0.0):
    """Proportional moves of the end effector towards target_fn() (a point, or a callable)."""
    obs = None
    for _ in range(steps):
        target = np.asarray(target_fn() if callable(target_fn) else target_fn, dtype=np.float64)
        ee = env.privileged().ee_pos
        if tol and np.abs(target - ee).max() < tol:
            break
        a = np.clip((target - ee) / 0.05, -1.0, 1.0)
        obs, *_ = env.step(np.r_[a, grip].astype(np.float32))
    return obs


@pytest.fixture
def servo():
    return _servo
