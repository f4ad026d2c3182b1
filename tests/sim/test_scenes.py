"""Scene generation: every seed compiles and steps without MuJoCo warnings, determinism, splits."""

import math

import mujoco
import numpy as np
import pytest

from val_lerobot.constants import ENV_OBS_ENV_STATE, ENV_OBS_IMAGE, ENV_OBS_STATE
from val_lerobot.sim import splits
from val_lerobot.sim.objects import MAX_FOOTPRINT_RADIUS, MAX_HEIGHT, MIN_HEIGHT, N_GEOMETRIES, geometry
from val_lerobot.sim.scene import (
    BOX_HALF,
    CABINET_HALF,
    CABINET_HALF_WIDTH,
    COLUMN_JITTER,
    COLUMN_PITCH,
    WORKSPACE_HIGH,
    WORKSPACE_LOW,
    _in_sweep,
    sample_scene,
)
from val_lerobot.sim.state import IDX

# 40 training and 20 held-out seeds, spread over the ranges.
SCENE_SAMPLE = [int(s) for s in np.linspace(0, 999_999, 40)] + [
    int(s) for s in np.linspace(1_000_000, 1_999_999, 20)
]


def _warnings(data) -> dict[str, int]:
    return {mujoco.mjtWarning(i).name: int(w.number) for i, w in enumerate(data.warning) if w.number}


def test_every_sampled_scene_steps_one_second_without_warnings(env):
    rng = np.random.default_rng(0)
    failures = []
    for seed in SCENE_SAMPLE:
        obs, info = env.reset(options={"scene_seed": seed})
        for _ in range(5):  # 5 control steps = 1 s at 5 Hz
            a = rng.uniform(-1, 1, 4).astype(np.float32)
            obs, reward, terminated, truncated, info = env.step(a)
        w = _warnings(env.data)
        if w:
            failures.append(f"seed {seed}: MuJoCo warnings {w}")
        for key in (ENV_OBS_STATE, ENV_OBS_ENV_STATE):
            if not np.isfinite(obs[key]).all():
                failures.append(f"seed {seed}: non-finite {key}: {obs[key]}")
        if obs[ENV_OBS_IMAGE].std() < 5:
            failures.append(f"seed {seed}: blank-looking image (std {obs[ENV_OBS_IMAGE].std():.1f})")
    assert not failures, "\n".join(failures)


def test_same_seed_gives_identical_images_and_states(env):
    rng = np.random.default_rng(1)
    actions = rng.uniform(-1, 1, (6, 4)).astype(np.float32)

    def run(seed):
        obs, _ = env.reset(options={"scene_seed": seed})
        frames = [obs]
        for a in actions:
            frames.append(env.step(a)[0])
        return frames

    first = run(17)
    run(23)  # another scene in between: the model is rebuilt (and comes from the cache)
    second = run(17)
    for a, b in zip(first, second):
        for key in a:
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    from val_lerobot.sim.env import SawyerAffordanceEnv

    fresh = SawyerAffordanceEnv(scene_seed=17)
    try:
        obs, _ = fresh.reset()
        np.testing.assert_array_equal(obs[ENV_OBS_IMAGE], first[0][ENV_OBS_IMAGE])
        np.testing.assert_array_equal(obs[ENV_OBS_ENV_STATE], first[0][ENV_OBS_ENV_STATE])
    finally:
        fresh.close()


def test_different_seeds_differ(env):
    images, specs = [], []
    for seed in range(8):
        obs, _ = env.reset(options={"scene_seed": seed})
        images.append(obs[ENV_OBS_IMAGE].astype(np.int32))
        specs.append(sample_scene(seed))
    for i in range(len(images)):
        for j in range(i + 1, len(images)):
            assert specs[i] != specs[j]
            assert np.abs(images[i] - images[j]).mean() > 1.0, f"seeds {i} and {j} render alike"


def test_sample_scene_is_deterministic_and_varied():
    assert sample_scene(123) == sample_scene(123)
    specs = [sample_scene(s) for s in range(400)]
    for name in ["handle_drawer", "button", "button_drawer", "box"]:
        frac = np.mean([getattr(s, name) is not None for s in specs])
        assert 0.6 < frac < 0.95, f"{name} present in {frac:.0%} of scenes"
    assert all(s.object is not None for s in specs)  # lift_object is always possible
    assert len({tuple(sorted(s.items)) for s in specs}) >= 4  # which items exist varies
    for s in specs:
        if s.button_drawer is not None:
            assert s.button is not None, f"seed {s.seed}: button drawer without its button"
    assert len({s.object.geometry_id for s in specs if s.object}) > 50
    hues = {tuple(s.box.rgba) for s in specs if s.box}
    assert len(hues) > 100


def _footprint(p, half_x, half_y):
    """Corners of an item's rectangle on the table."""
    c, s_ = math.cos(p.yaw), math.sin(p.yaw)
    return [(p.x + c * dx - s_ * dy, p.y + s_ * dx + c * dy) for dx, dy in
            [(-half_x, -half_y), (half_x, -half_y), (half_x, half_y), (-half_x, half_y)]]


def test_back_row_items_stand_side_by_side_and_the_object_clear_of_every_drawer():
    for seed in list(range(300)) + list(range(1_000_000, 1_000_100)):
        s = sample_scene(seed)
        row = [(n, getattr(s, n)) for n in ("handle_drawer", "button_drawer", "box") if getattr(s, n) is not None]
        assert len(row) >= 2, seed
        ys = sorted(p.y for _, p in row)
        assert all(b - a >= COLUMN_PITCH - 2 * COLUMN_JITTER - 1e-9 for a, b in zip(ys, ys[1:])), seed
        for name, p in row:
            half = (BOX_HALF, BOX_HALF) if name == "box" else (CABINET_HALF, CABINET_HALF_WIDTH)
            for x, y in _footprint(p, *half):
                assert WORKSPACE_LOW[0] - 0.04 <= x <= WORKSPACE_HIGH[0] and abs(y) <= 0.23, (seed, name, x, y)
        assert (s.button is None) == (s.button_drawer is None), seed
        if s.button is not None:
            assert (s.button.x, s.button.y) == (s.button_drawer.x, s.button_drawer.y)  # on its drawer's cabinet
        assert s.object is not None
        for cab in (s.handle_drawer, s.button_drawer):
            if cab is not None:
                assert not _in_sweep(s.object.x, s.object.y, cab, MAX_FOOTPRINT_RADIUS), seed


def test_every_heldout_scene_affords_three_tasks(env):
    for seed in range(1_000_000, 1_000_060):
        _, info = env.reset(options={"scene_seed": seed})
        assert len(info["tasks"]) >= 3, (seed, info["tasks"])


def test_most_scenes_afford_several_tasks(env):
    counts = []
    for seed in range(0, 60, 3):
        _, info = env.reset(options={"scene_seed": seed})
        counts.append(len(info["tasks"]))
    assert min(counts) >= 1
    assert np.mean(counts) >= 2.5, counts


def test_heldout_geometries_never_in_training_seeds():
    assert N_GEOMETRIES >= 100
    assert len(splits.HELDOUT_GEOMETRIES) >= 20
    assert not set(splits.HELDOUT_GEOMETRIES) & set(splits.TRAIN_GEOMETRIES)
    assert set(splits.HELDOUT_GEOMETRIES) | set(splits.TRAIN_GEOMETRIES) == set(range(N_GEOMETRIES))
    held = set(splits.HELDOUT_GEOMETRIES)
    train_used, heldout_used = set(), set()
    for seed in list(range(3000)) + list(range(999_000, 1_000_000)):
        s = sample_scene(seed)
        assert s.split == "train"
        if s.object:
            assert s.object.geometry_id not in held, f"training seed {seed} uses held-out geometry"
            train_used.add(s.object.geometry_id)
    for seed in range(1_000_000, 1_001_000):
        s = sample_scene(seed)
        assert s.split == "heldout"
        if s.object:
            assert s.object.geometry_id in held, f"held-out seed {seed} uses a training geometry"
            heldout_used.add(s.object.geometry_id)
    assert train_used == set(splits.TRAIN_GEOMETRIES)
    assert heldout_used == held


def test_seed_ranges_are_disjoint_and_split_of_rejects_others():
    assert not set(range(0, 10)) & set(splits.HELDOUT_SEEDS)
    assert splits.TRAIN_SEEDS.stop <= splits.HELDOUT_SEEDS.start
    assert splits.split_of(0) == "train" and splits.split_of(1_500_000) == "heldout"
    with pytest.raises(ValueError, match="outside the known splits"):
        splits.split_of(-1)
    with pytest.raises(ValueError, match="outside the known splits"):
        sample_scene(5_000_000)


def test_geometries_are_distinct_and_graspable():
    seen = set()
    for i in range(N_GEOMETRIES):
        g = geometry(i)
        key = tuple((p.type, tuple(round(x, 4) for x in p.size)) for p in g.parts)
        assert key not in seen, f"geometry {i} duplicates another"
        seen.add(key)
        assert MIN_HEIGHT - 1e-9 <= g.height <= MAX_HEIGHT + 1e-9
        for p in g.parts:
            # The horizontal reach of each part, recomputed from its placement and size.
            if p.type == "box":
                reach = math.hypot(p.size[0], p.size[1])
            elif p.type == "capsule" and abs(p.quat[0]) < 0.99:  # lying on its side
                reach = p.size[0] + p.size[1]
            else:
                reach = math.hypot(p.pos[0], p.pos[1]) + p.size[0]
            assert reach <= MAX_FOOTPRINT_RADIUS + 1e-9, f"geometry {i} part {p} wider than the gripper allows"
        assert g.parts[0].type in ("box", "cylinder"), f"geometry {i} stands on a round part"
    assert len({len(geometry(i).parts) for i in range(N_GEOMETRIES)}) >= 3


def test_objects_rest_on_the_table_at_reset(blind_env):
    for seed in range(0, 40):
        obs, _ = blind_env.reset(options={"scene_seed": seed})
        s = obs[ENV_OBS_ENV_STATE]
        if s[IDX["object_present"]] > 0.5:
            assert abs(s[IDX["object_z"]]) < 0.005, f"seed {seed}: object at z={s[IDX['object_z']]}"
            tilt = float(np.hypot(s[IDX["object_qx"]], s[IDX["object_qy"]]))
            assert tilt < 0.05, f"seed {seed}: object tipped over at reset (quat xy norm {tilt:.3f})"


def test_same_seed_renders_identically_in_another_process(env):
    """Collection runs in worker processes: a scene must look the same in every process."""
    import hashlib
    import subprocess
    import sys

    code = (
        "import hashlib, numpy as np\n"
        "from val_lerobot.sim.env import SawyerAffordanceEnv\n"
        "e = SawyerAffordanceEnv(scene_seed=31)\n"
        "obs, _ = e.reset()\n"
        "obs = e.step(np.array([0.5, -0.5, -0.5, 1.0], np.float32))[0]\n"
        "print(hashlib.sha256(obs['image'].tobytes() + obs['env_state'].tobytes()).hexdigest())\n"
        "e.close()\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    obs, _ = env.reset(options={"scene_seed": 31})
    obs = env.step(np.array([0.5, -0.5, -0.5, 1.0], np.float32))[0]
    here = hashlib.sha256(obs[ENV_OBS_IMAGE].tobytes() + obs[ENV_OBS_ENV_STATE].tobytes()).hexdigest()
    assert out.stdout.strip().splitlines()[-1] == here


def test_the_camera_draws_the_hand_but_not_the_arm_links(env):
    """The links are in a geom group the camera leaves undrawn; drawing that group would change the image."""
    from val_lerobot.sim.arm import CAMERA_HIDDEN_GROUP, HAND_BODY

    obs, _ = env.reset(options={"scene_seed": 31})
    for _ in range(3):  # bring the hand down and forward, into view
        obs = env.step(np.array([1.0, 0.0, -1.0, 0.0], np.float32))[0]
    model, renderer = env.model, env._renderer
    hand = model.body(HAND_BODY).id
    arm_links = [g for g in range(model.ngeom) if model.geom_bodyid[g] < hand and model.body_rootid[model.geom_bodyid[g]]
                 == model.body_rootid[hand]]
    assert arm_links and all(model.geom_group[g] == CAMERA_HIDDEN_GROUP for g in arm_links)
    assert renderer._opt.geomgroup[CAMERA_HIDDEN_GROUP] == 0
    default = renderer.render(env.data)
    assert np.array_equal(default, obs[ENV_OBS_IMAGE])
    renderer._opt.geomgroup[CAMERA_HIDDEN_GROUP] = 1
    try:
        with_links = renderer.render(env.data)
    finally:
        renderer._opt.geomgroup[CAMERA_HIDDEN_GROUP] = 0
    assert (np.abs(with_links.astype(int) - default.astype(int)) > 8).any(-1).sum() > 20
