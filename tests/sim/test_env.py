"""The gymnasium env: API per the sim contract, control, workspace, gripper, drawers, button."""

import gymnasium as gym
import numpy as np
import pytest

from val_lerobot.constants import ACTION_SCALE, ENV_OBS_ENV_STATE, ENV_OBS_IMAGE, ENV_OBS_STATE, GYM_ENV_ID
from val_lerobot.sim.scene import BUTTON_PRESS_DEPTH, DRAWER_TRAVEL, EE_HOME, WORKSPACE_HIGH, WORKSPACE_LOW, sample_scene
from val_lerobot.sim.state import ENV_STATE_DIM, IDX
from val_lerobot.sim.tasks import TASKS


def _seed_with(pred, start=0):
    """First scene seed from `start` whose spec satisfies pred."""
    for seed in range(start, start + 500):
        if pred(sample_scene(seed)):
            return seed
    raise AssertionError("no such scene in 500 seeds")


def test_make_reset_step_per_contract():
    env = gym.make(GYM_ENV_ID, scene_seed=5, image_size=32, max_episode_steps=3)
    try:
        obs, info = env.reset()
        assert set(obs) == {ENV_OBS_IMAGE, ENV_OBS_STATE, ENV_OBS_ENV_STATE}
        assert obs[ENV_OBS_IMAGE].shape == (32, 32, 3) and obs[ENV_OBS_IMAGE].dtype == np.uint8
        assert obs[ENV_OBS_STATE].shape == (4,) and obs[ENV_OBS_STATE].dtype == np.float32
        assert obs[ENV_OBS_ENV_STATE].shape == (ENV_STATE_DIM,) and obs[ENV_OBS_ENV_STATE].dtype == np.float32
        assert env.observation_space.contains(obs)
        np.testing.assert_allclose(obs[ENV_OBS_STATE][:3], EE_HOME, atol=2e-3)
        assert obs[ENV_OBS_STATE][3] == pytest.approx(1.0, abs=0.02)  # gripper starts open
        assert info["scene_seed"] == 5 and info["split"] == "train"
        assert set(info["tasks"]) <= set(TASKS) and info["tasks"]
        truncs = []
        for _ in range(3):
            obs, reward, terminated, truncated, info = env.step(np.zeros(4, np.float32))
            assert reward == 0.0 and terminated is False
            truncs.append(truncated)
        assert truncs == [False, False, True]
        assert env.render().shape == (32, 32, 3)
        # Switch scene: held-out seeds report their split.
        obs, info = env.reset(options={"scene_seed": 1_000_003})
        assert info["scene_seed"] == 1_000_003 and info["split"] == "heldout"
    finally:
        env.close()


def test_gymnasium_env_checker_passes_with_warnings_as_errors():
    import warnings

    from gymnasium.utils.env_checker import check_env

    # Made through gymnasium.make: the checker reads the spec to try the render modes.
    for env in (gym.make(GYM_ENV_ID, scene_seed=2, render_mode="rgb_array").unwrapped, gym.make(GYM_ENV_ID).unwrapped):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                check_env(env)
        finally:
            env.close()


def test_make_without_a_scene_draws_one_per_seeded_reset_from_its_split():
    env = gym.make(GYM_ENV_ID, image_size=32)
    held = gym.make(GYM_ENV_ID, image_size=32, split="heldout")
    try:
        assert env.spec.max_episode_steps == 75
        first = env.reset(seed=4)[1]["scene_seed"]
        following = [env.reset()[1]["scene_seed"] for _ in range(3)]
        assert env.reset(seed=4)[1]["scene_seed"] == first  # deterministic per seed
        assert len({first, *following}) == 4  # a plain reset loop goes through new scenes
        assert all(s < 1_000_000 for s in (first, *following))
        h = held.reset(seed=4)[1]
        assert h["split"] == "heldout" and h["scene_seed"] >= 1_000_000
        assert env.reset(seed=4, options={"scene_seed": 17})[1]["scene_seed"] == 17  # the option still rules
        long = gym.make(GYM_ENV_ID, scene_seed=1, render=False, max_episode_steps=80)
        long.reset()
        truncated = [long.step(np.zeros(4, np.float32))[3] for _ in range(80)]
        assert long.spec.max_episode_steps == 80 and truncated.index(True) == 79  # make's horizon, not 75
        long.close()
        with pytest.raises(ValueError, match="split"):
            gym.make(GYM_ENV_ID, split="test")
    finally:
        env.close()
        held.close()


def test_close_releases_the_renderer():
    from val_lerobot.sim.env import SawyerAffordanceEnv

    env = SawyerAffordanceEnv(scene_seed=1)
    env.reset()
    env.close()
    assert env._renderer is None
    env.close()  # idempotent


def test_action_moves_the_end_effector_by_action_scale(env):
    # start mid-workspace (home is near the top of the workspace box), so that no move is clipped
    env.reset(options={"scene_seed": _seed_with(lambda s: True), "hand_offset": (0.08, 0.0, -0.08)})
    rest = np.array([0, 0, 0, -1], np.float32)
    for axis in range(3):
        for sign in (1.0, -1.0):
            before = env.privileged().ee_pos
            a = rest.copy()
            a[axis] = sign
            env.step(a)
            one_step = env.privileged().ee_pos - before
            # Most of the motion happens within the control step itself...
            assert sign * one_step[axis] > 0.85 * ACTION_SCALE, (axis, sign, one_step)
            env.step(rest)
            moved = env.privileged().ee_pos - before
            # ...and the end effector settles ACTION_SCALE away, without moving along other axes.
            assert sign * moved[axis] == pytest.approx(ACTION_SCALE, abs=0.003), (axis, sign, moved)
            assert np.abs(np.delete(moved, axis)).max() < 0.003, (axis, sign, moved)
    # Half an action moves half as far (velocity control, not bang-bang).
    before = env.privileged().ee_pos
    env.step(np.array([0.5, 0, 0, -1], np.float32))
    env.step(rest)
    assert env.privileged().ee_pos[0] - before[0] == pytest.approx(ACTION_SCALE / 2, abs=0.003)


def test_workspace_bounds_hold(blind_env):
    blind_env.reset(options={"scene_seed": 3})
    rng = np.random.default_rng(0)
    for corner in range(8):
        direction = np.array([1 if corner & 1 else -1, 1 if corner & 2 else -1, 1 if corner & 4 else -1], float)
        for _ in range(14):
            a = np.r_[direction, rng.uniform(-1, 1)].astype(np.float32)
            obs, *_ = blind_env.step(a)
            target = blind_env.privileged().ee_target
            assert np.all(target >= WORKSPACE_LOW - 1e-9) and np.all(target <= WORKSPACE_HIGH + 1e-9)
            ee = obs[ENV_OBS_STATE][:3]
            # The welded hand lags a fast move, and at table height the back-row items it runs into push it
            # sideways (the target itself stays inside, asserted above): up to ~2.5 cm here.
            assert np.all(ee >= WORKSPACE_LOW - 0.03) and np.all(ee <= WORKSPACE_HIGH + 0.03), ee


def test_actions_are_clipped_to_unit_box(blind_env):
    blind_env.reset(options={"scene_seed": 3})
    before = blind_env.privileged().ee_pos
    blind_env.step(np.array([10.0, 0, 0, -1], np.float32))
    blind_env.step(np.zeros(4, np.float32))
    assert blind_env.privileged().ee_pos[0] - before[0] == pytest.approx(ACTION_SCALE, abs=0.004)


def test_gripper_closes_and_opens(blind_env):
    blind_env.reset(options={"scene_seed": 0})
    for _ in range(2):
        obs, *_ = blind_env.step(np.array([0, 0, 0, 1], np.float32))
    assert obs[ENV_OBS_STATE][3] < 0.02
    for _ in range(2):
        obs, *_ = blind_env.step(np.array([0, 0, 0, -1], np.float32))
    assert obs[ENV_OBS_STATE][3] > 0.98


def test_handle_drawer_opens_by_pulling_its_handle(blind_env, servo):
    """Scripted from privileged positions: hook the closed fingers behind the handle and pull."""
    seeds = [s for s in range(200) if sample_scene(s).handle_drawer and sample_scene(s).handle_drawer_opening == 0][:3]
    for seed in seeds:
        env = blind_env
        obs, info = env.reset(options={"scene_seed": seed})
        goal = None
        assert "open_drawer" in info["tasks"]
        p = env.privileged()
        axis = p.handle_drawer_axis
        behind = p.handle_pos - axis * 0.03  # between the handle bar and the drawer front
        servo(env, behind + [0, 0, 0.08], 1.0, 12, tol=0.004)
        servo(env, behind + [0, 0, -0.01], 1.0, 8, tol=0.004)
        servo(env, behind + axis * 0.15 + [0, 0, -0.01], 1.0, 8)
        s = env.env_state()
        assert s[IDX["handle_drawer_opening"]] > 0.8 * DRAWER_TRAVEL, f"seed {seed}: opened only {s[4]:.3f} m"
        goal = s
        assert TASKS["open_drawer"].success(goal, s)
        # And push it closed again.
        p = env.privileged()
        servo(env, p.handle_pos - axis * 0.03 + [0, 0, -0.01], 1.0, 4)
        servo(env, p.handle_pos - axis * 0.2 + [0, 0, -0.01], 1.0, 8)
        s = env.env_state()
        assert s[IDX["handle_drawer_opening"]] < 0.02, f"seed {seed}: closed only to {s[4]:.3f} m"


def test_pressing_the_button_latches_it_down_and_opens_the_button_drawer(blind_env, servo):
    seed = _seed_with(lambda s: s.button is not None)
    env = blind_env
    obs, info = env.reset(options={"scene_seed": seed})
    assert "press_button" in info["tasks"]
    servo(env, lambda: env.privileged().button_pos + [0, 0, 0.06], 1.0, 12, tol=0.004)
    servo(env, lambda: env.privileged().button_pos + [0, 0, -0.012], 1.0, 3)
    assert env.privileged().button_pressed
    servo(env, lambda: env.privileged().button_pos + [0, 0, 0.1], 1.0, 6)
    s = env.env_state()
    assert s[IDX["button_pressed"]] == 1.0
    assert s[IDX["button_depth"]] >= BUTTON_PRESS_DEPTH  # the latch holds the cap down, the hand gone
    assert s[IDX["button_drawer_opening"]] > 0.8 * DRAWER_TRAVEL
    assert TASKS["press_button"].success(s, s)
    env.reset()
    assert env.env_state()[IDX["button_depth"]] < 0.002 and not env.privileged().button_pressed  # reset releases it


def test_the_latched_button_shows_its_pressed_colour_on_a_large_top(env):
    """At 48x48 the pressed cap's colour change covers at least 20 pixels, around where the camera model puts the cap."""
    from val_lerobot.sim.camera import CameraView
    from val_lerobot.sim.scene import BUTTON_TOP

    seed = _seed_with(lambda s: s.button is not None)
    obs, _ = env.reset(options={"scene_seed": seed})
    saved = env.item_state()
    env._set_latch(True)
    pressed = env.restore_items(saved, ())  # re-render only: the latch changed, nothing moved
    changed = (np.abs(pressed.astype(int) - obs[ENV_OBS_IMAGE].astype(int)) > 8).any(-1)
    assert changed.sum() >= 20, changed.sum()
    u, v = CameraView(env.model).project([(env.scene.button.x, env.scene.button.y, BUTTON_TOP)])[0]
    vs, us = np.nonzero(changed)
    assert abs(us.mean() - u) < 3 and abs(vs.mean() - v) < 3, (us.mean(), vs.mean(), u, v)
    env._set_latch(False)
    assert np.array_equal(env.restore_items(saved, ()), obs[ENV_OBS_IMAGE])


def test_object_can_be_grasped_and_lifted(blind_env, servo):
    seed = _seed_with(lambda s: s.object is not None)
    env = blind_env
    env.reset(options={"scene_seed": seed})
    p = env.privileged()
    above = p.object_pos + [0, 0, 0.12]
    grasp = p.object_pos + [0, 0, max(0.02, p.object_grasp_height)]
    servo(env, above, -1.0, 12, tol=0.004)
    servo(env, grasp, -1.0, 8, tol=0.003)
    servo(env, grasp, 1.0, 3)
    servo(env, grasp + [0, 0, 0.15], 1.0, 5)
    s = env.env_state()
    assert s[IDX["object_z"]] > 0.1, f"seed {seed}: object at z={s[IDX['object_z']]:.3f}"
    assert TASKS["lift_object"].success(s, s)
    assert 0.1 < env.privileged().gripper < 0.95  # fingers stopped on the object


def test_privileged_matches_the_state_vector(env):
    seed = _seed_with(lambda s: all(getattr(s, n) is not None for n in ("handle_drawer", "button", "box", "object")))
    obs, _ = env.reset(options={"scene_seed": seed})
    p = env.privileged()
    s = obs[ENV_OBS_ENV_STATE]
    np.testing.assert_allclose(p.ee_pos, obs[ENV_OBS_STATE][:3], atol=1e-6)
    np.testing.assert_allclose(p.object_pos, s[IDX["object_x"] : IDX["object_z"] + 1], atol=1e-6)
    assert p.handle_drawer_present and p.button_present and p.box_present and p.object_present
    np.testing.assert_allclose(np.linalg.norm(p.handle_drawer_axis), 1.0)
    # The handle is where the model's handle geom is.
    np.testing.assert_allclose(p.handle_pos, env.data.geom("handle_drawer_handle").xpos, atol=1e-6)
    np.testing.assert_allclose(p.button_pos[:2], env.data.body("button").xpos[:2], atol=1e-6)
    np.testing.assert_allclose(p.box_centre[:2], env.data.body("box").xpos[:2], atol=1e-6)


def test_arm_joints_follow_and_stay_clear_of_their_limits(blind_env):
    """The weld moves the real joints (so the model's Jacobian is meaningful) without pinning any at a limit."""
    import mujoco

    from val_lerobot.sim import arm

    env = blind_env
    env.reset(options={"scene_seed": 5})
    m = env.model
    jid = [m.joint(n).id for n in arm.ARM_JOINTS]
    lo, hi = m.jnt_range[jid].T
    qadr, dadr = arm.arm_qpos_adr(m), arm.arm_dof_adr(m)
    q0 = env.data.qpos[qadr].copy()
    rng = np.random.default_rng(3)
    margin = np.inf
    for _ in range(150):
        env.step(rng.uniform(-1, 1, 4).astype(np.float32))
        q = env.data.qpos[qadr]
        margin = min(margin, float(np.min(np.minimum(q - lo, hi - q))))
    assert margin > 0.2, f"an arm joint came within {margin:.3f} rad of its limit"
    assert np.abs(env.data.qpos[qadr] - q0).max() > 0.1
    # A small joint motion along the Jacobian predicts the end-effector motion.
    sid = m.site(arm.EE_SITE).id
    base = mujoco.MjData(m)
    base.qpos[:] = env.data.qpos
    mujoco.mj_kinematics(m, base)
    mujoco.mj_comPos(m, base)
    jacp = np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, base, jacp, None, sid)
    dq = np.full(7, 1e-3)
    moved = mujoco.MjData(m)
    moved.qpos[:] = base.qpos
    moved.qpos[qadr] += dq
    mujoco.mj_kinematics(m, moved)
    np.testing.assert_allclose(moved.site_xpos[sid] - base.site_xpos[sid], jacp[:, dadr] @ dq, atol=2e-5)


def test_a_hand_offset_starts_the_hand_there_and_the_default_start_is_unchanged():
    env = gym.make(GYM_ENV_ID, scene_seed=5, image_size=32, max_episode_steps=10)
    try:
        home, _ = env.reset()
        again, _ = env.reset(options={"hand_offset": np.zeros(3)})  # a zero offset is the home start itself
        np.testing.assert_array_equal(home[ENV_OBS_IMAGE], again[ENV_OBS_IMAGE])
        np.testing.assert_array_equal(home[ENV_OBS_STATE], again[ENV_OBS_STATE])
        offset = np.array([0.1, -0.025, -0.1])  # into the camera's view (home is above its top edge)
        obs, _ = env.reset(options={"hand_offset": offset})
        np.testing.assert_allclose(obs[ENV_OBS_STATE][:3], EE_HOME + offset, atol=2e-3)
        assert obs[ENV_OBS_STATE][3] == pytest.approx(1.0, abs=0.02)  # still open
        assert np.abs(obs[ENV_OBS_IMAGE].astype(int) - home[ENV_OBS_IMAGE].astype(int)).sum() > 0
        np.testing.assert_allclose(obs[ENV_OBS_ENV_STATE], home[ENV_OBS_ENV_STATE], atol=1e-3)  # the scene is not touched
        # the hand rests there: a zero action leaves it, as at home
        moved, *_ = env.step(np.zeros(4, np.float32))
        np.testing.assert_allclose(moved[ENV_OBS_STATE][:3], obs[ENV_OBS_STATE][:3], atol=1e-3)
        # and it is where a plain reset puts it next time: the offset is per reset
        home2, _ = env.reset()
        np.testing.assert_array_equal(home2[ENV_OBS_STATE], home[ENV_OBS_STATE])
        for bad in ([0.2, 0, 0], [0.01, 0.01], [np.nan, 0, 0]):
            with pytest.raises(ValueError, match="hand_offset must be 3 finite offsets"):
                env.reset(options={"hand_offset": bad})
    finally:
        env.close()


def test_start_offsets_are_seeded_per_episode_and_bounded():
    from val_lerobot.sim.starts import hand_offset

    assert hand_offset(0.0, 7) is None
    a = np.stack([hand_offset(0.03, s) for s in range(2000)])
    assert np.abs(a).max() <= 0.03 and a.shape == (2000, 3)
    # uniform on [-0.03, 0.03] per axis: mean 0 (sd of the mean 0.0004), sd 0.03 / sqrt(3) = 0.0173
    np.testing.assert_allclose(a.mean(0), 0, atol=0.002)
    np.testing.assert_allclose(a.std(0), 0.03 / np.sqrt(3), rtol=0.05)
    np.testing.assert_array_equal(hand_offset(0.03, 1_000_002, 4), hand_offset(0.03, 1_000_002, 4))
    assert not np.allclose(hand_offset(0.03, 1_000_002, 4), hand_offset(0.03, 1_000_002, 5))


def test_camera_frames_the_workspace_at_about_a_centimetre_per_pixel_and_home_is_out_of_view():
    from val_lerobot.sim.camera import CameraView
    from val_lerobot.sim.scene import CAMERA_TARGET, compile_scene

    view = CameraView(compile_scene(sample_scene(1_000_000)))
    assert max(view.pixel_size(CAMERA_TARGET)) <= 1.1
    assert view.coverage(WORKSPACE_LOW, WORKSPACE_HIGH) >= 0.7
    table = (*WORKSPACE_LOW[:2], 0.0), (*WORKSPACE_HIGH[:2], 0.0)
    assert view.coverage(*table) >= 0.7  # the workspace's own table area, not only the box above it
    u, v = view.project([EE_HOME])[0]
    assert v < 0  # the hand at home is above the image's top edge: it hides no item


def test_rendering_is_anti_aliased_by_area_downsampling():
    """The 48x48 frame is the 2x2 block mean of a 96x96 render: edges get intermediate values."""
    from val_lerobot.sim.env import SawyerAffordanceEnv
    from val_lerobot.sim.render import SUPERSAMPLE, SceneRenderer

    env = SawyerAffordanceEnv(scene_seed=1_000_000)
    try:
        obs, _ = env.reset()
        big = SceneRenderer(env.model, 48 * SUPERSAMPLE, 48 * SUPERSAMPLE, "front", supersample=1)
        try:
            hi = big.render(env.data).astype(np.int64)
        finally:
            big.close()
        blocks = hi.reshape(48, SUPERSAMPLE, 48, SUPERSAMPLE, 3).mean(axis=(1, 3))
        assert np.abs(blocks - obs[ENV_OBS_IMAGE]).max() <= 1
        assert SUPERSAMPLE >= 2
    finally:
        env.close()
