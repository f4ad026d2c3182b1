"""The simulated Sawyer affordance scene as a gymnasium env (`constants.GYM_ENV_ID`).

Control: 5 Hz; an action (dx, dy, dz, gripper) in [-1, 1] moves the mocap target of the end
effector by up to ACTION_SCALE m per axis (orientation fixed, gripper pointing down), clipped to
the workspace box, and sets the finger target (-1 fully open, +1 fully closed). The target is
moved in a few increments within the control step (smooth motion; SUBSTEPS physics steps in all).
The env has no goal: reward is 0.0 and episodes only truncate, after max_episode_steps.

Scenes: `scene_seed=s` fixes the scene (a reset stays in the scene the env is in);
`scene_seed=None` (what `gymnasium.make(GYM_ENV_ID)` gives) draws a new scene of `split` at every
reset from the env's random generator, so `reset(seed=k)` picks the same scene for the same k and a
plain `reset()` loop goes through new scenes. `reset(options={"scene_seed": s})` always builds scene s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from val_lerobot.constants import (
    ACTION_SCALE,
    CAMERA,
    CONTROL_HZ,
    ENV_OBS_ENV_STATE,
    ENV_OBS_IMAGE,
    ENV_OBS_STATE,
    IMAGE_SIZE,
)
from val_lerobot.sim import arm
from val_lerobot.sim.scene import (
    BUTTON_CAP_GEOM,
    BUTTON_PRESS_DEPTH,
    BUTTON_TOP,
    BUTTON_TRAVEL,
    DRAWER_FLOOR_TOP,
    DRAWER_FLOOR_X,
    DRAWER_TRAVEL,
    EE_HOME,
    HANDLE_X,
    HANDLE_Z,
    SUBSTEPS,
    TIMESTEP,
    WORKSPACE_HIGH,
    WORKSPACE_LOW,
    SceneSpec,
    compile_scene,
    home_arm_qpos,
    sample_scene,
)
from val_lerobot.sim.splits import HELDOUT_SEEDS, TRAIN_SEEDS
from val_lerobot.sim.starts import MAX_HAND_OFFSET
from val_lerobot.sim.state import ENV_STATE_DIM, IDX
from val_lerobot.sim.tasks import possible_tasks

MOCAP_INCREMENTS = 5
"""Physics runs in this many chunks per control step; the mocap target moves between chunks."""
MOCAP_RAMP = 2
"""The target reaches its new position after this many chunks and rests for the others, so the
end effector arrives within the control step."""
MAX_LEAD = 0.05
"""The target never leads the end effector by more than this per axis (m): no wind-up when blocked."""

_WS_LOW, _WS_HIGH = WORKSPACE_LOW.tolist(), WORKSPACE_HIGH.tolist()
_I_HD_OPEN, _I_BD_OPEN = IDX["handle_drawer_opening"], IDX["button_drawer_opening"]
_I_BTN_DEPTH, _I_BTN_PRESSED, _I_OBJ = IDX["button_depth"], IDX["button_pressed"], IDX["object_x"]
assert IDX["object_qz"] == _I_OBJ + 6

assert SUBSTEPS % MOCAP_INCREMENTS == 0
assert abs(SUBSTEPS * TIMESTEP - 1.0 / CONTROL_HZ) < 1e-9


MAX_EPISODE_STEPS = 75
"""Default truncation horizon (control steps); also the registered spec's `max_episode_steps`."""
SPLITS = {"train": TRAIN_SEEDS, "heldout": HELDOUT_SEEDS}
"""The scene-seed ranges a scene is drawn from when the env has no fixed scene (sim/splits.py)."""

START_SETTLE_STEPS = 2
"""Control periods of physics that an offset start (reset's `hand_offset`) gets for the hand to arrive."""


def start_position(hand_offset) -> np.ndarray:
    """Where the hand starts: EE_HOME itself (None or a zero offset), or EE_HOME + `hand_offset` (3 floats, m,
    each within MAX_HAND_OFFSET, the result inside the workspace); ValueError otherwise."""
    if hand_offset is None:
        return EE_HOME
    offset = np.asarray(hand_offset, dtype=np.float64)
    if offset.shape != (3,) or not np.isfinite(offset).all() or np.abs(offset).max() > MAX_HAND_OFFSET:
        raise ValueError(f"hand_offset must be 3 finite offsets (x, y, z) of at most {MAX_HAND_OFFSET} m from "
                         f"the home position {EE_HOME.tolist()}, got {hand_offset!r}")
    if not offset.any():
        return EE_HOME
    return np.clip(EE_HOME + offset, WORKSPACE_LOW, WORKSPACE_HIGH)


@dataclass
class Privileged:
    """Ground truth for scripted policies ONLY (never shown to a learner). World frame, metres.

    Absent items have `*_present = False` and zero vectors.
    """

    ee_pos: np.ndarray
    """End-effector (grasp point between the fingertips) position."""
    gripper: float
    """Gripper opening in [0, 1] (1 = fully open)."""
    ee_target: np.ndarray
    """Current mocap target of the end effector."""
    object_present: bool
    object_pos: np.ndarray
    """Object frame origin: centre of its footprint on its bottom face."""
    object_quat: np.ndarray
    object_height: float
    """Height of the object's top above its bottom face."""
    object_grasp_height: float
    """Suggested grasp height above the object's bottom face (middle of its base part)."""
    object_geometry: int
    handle_drawer_present: bool
    handle_pos: np.ndarray
    """Centre of the handle bar."""
    handle_drawer_axis: np.ndarray
    """Unit vector (world) along which the handle drawer slides out."""
    handle_drawer_opening: float
    handle_drawer_interior: np.ndarray
    """Centre of the handle drawer's floor (top surface)."""
    button_present: bool
    button_pos: np.ndarray
    """Centre of the button's top face (moves down as it is pressed)."""
    button_pressed: bool
    button_drawer_present: bool
    button_drawer_axis: np.ndarray
    button_drawer_opening: float
    button_drawer_interior: np.ndarray
    box_present: bool
    box_centre: np.ndarray
    """Centre of the box floor (top surface)."""
    box_yaw: float
    drawer_travel: float = DRAWER_TRAVEL


def _rot_z(yaw: float, v) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])


class SawyerAffordanceEnv(gym.Env):
    """Sawyer arm, two drawers, a button, a box and an object; randomized by a scene seed.

    Args:
        scene_seed: the scene (layout, colours, object) to build and keep; None: a new scene of `split`
            at every reset, drawn from the env's generator (`reset(seed=k)`: the same scene for the same k).
            `reset(options={"scene_seed": s})` switches to scene s either way, and
            `reset(options={"hand_offset": (dx, dy, dz)})` starts the hand that
            far (m) from its home position (sim/starts.py draws such offsets).
        image_size: side of the square camera image (pixels).
        max_episode_steps: truncation horizon (control steps); None: the env never truncates itself (what
            `gymnasium.make` builds: its TimeLimit wrapper holds the horizon, the spec's 75 or make's own).
        render: render a camera image per step; if False the image is all zeros (faster, for
            scripted policies that only read `privileged()`).
        render_mode: gymnasium render mode; only "rgb_array" (returns the last camera image).
        split: with scene_seed=None, the split scenes are drawn from: "train" or "heldout" (evaluation).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": CONTROL_HZ}

    def __init__(
        self,
        scene_seed: int | None = None,
        image_size: int = IMAGE_SIZE,
        max_episode_steps: int | None = MAX_EPISODE_STEPS,
        render: bool = True,
        render_mode: str | None = None,
        split: str = "train",
    ):
        super().__init__()
        if split not in SPLITS:
            raise ValueError(f"split must be one of {sorted(SPLITS)}, got {split!r}")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.split = split
        self.fixed_scene = None if scene_seed is None else int(scene_seed)
        self.image_size = int(image_size)
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.render_enabled = bool(render)
        self.render_mode = render_mode
        self.observation_space = gym.spaces.Dict(
            {
                ENV_OBS_IMAGE: gym.spaces.Box(0, 255, (self.image_size, self.image_size, 3), np.uint8),
                ENV_OBS_STATE: gym.spaces.Box(
                    np.array([-2.0, -2.0, -2.0, 0.0], np.float32), np.array([2.0, 2.0, 2.0, 1.0], np.float32)
                ),
                # Positions in metres within the room, angles in radians, flags and quaternions in [-1, 1].
                ENV_OBS_ENV_STATE: gym.spaces.Box(-10.0, 10.0, (ENV_STATE_DIM,), np.float32),
            }
        )
        self.action_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)
        self._renderer = None
        self.model: mujoco.MjModel | None = None
        self.data: mujoco.MjData | None = None
        self.scene: SceneSpec | None = None
        self._image = np.zeros((self.image_size, self.image_size, 3), np.uint8)
        # A fixed scene is built now; a drawn one at the first reset.
        self._load_scene(self.fixed_scene if self.fixed_scene is not None else SPLITS[split].start)

    # --- scene ---------------------------------------------------------------------------------
    def _load_scene(self, seed: int) -> None:
        spec = sample_scene(seed)
        from val_lerobot.sim.render import SUPERSAMPLE

        model = compile_scene(spec, framebuffer=max(256, self.image_size * SUPERSAMPLE))
        self.scene, self.model = spec, model
        self.data = mujoco.MjData(model)
        m = model
        self._ee_sid = m.site(arm.EE_SITE).id
        self._mocap = m.body(arm.MOCAP_BODY).mocapid[0]
        self._arm_qadr = arm.arm_qpos_adr(m)
        self._finger_qadr = np.array([m.jnt_qposadr[m.joint(n).id] for n in arm.FINGER_JOINTS])
        self._finger_act = np.array([m.actuator("finger_l_act").id, m.actuator("finger_r_act").id])
        self._home = home_arm_qpos(m)
        # Views into the MjData arrays, cached (each attribute access builds a new numpy view).
        d = self.data
        self._qpos, self._ctrl = d.qpos, d.ctrl
        self._ee_xpos = d.site_xpos[self._ee_sid]
        self._mocap_pos = d.mocap_pos[self._mocap]
        self._finger_q0, self._finger_q1 = (int(i) for i in self._finger_qadr)
        self._finger_act0, self._finger_act1 = (int(i) for i in self._finger_act)

        def qadr(joint):
            return int(m.jnt_qposadr[m.joint(joint).id])

        self._hd_q = qadr("handle_drawer_slide") if spec.handle_drawer else -1
        self._bd_q = qadr("button_drawer_slide") if spec.button_drawer else -1
        self._bd_act = m.actuator("button_drawer_act").id if spec.button_drawer else -1
        self._btn_q = qadr("button_slide") if spec.button else -1
        self._btn_act = m.actuator("button_act").id if spec.button else -1
        # The latched button's cap is drawn in its pressed colour (the renderer recolours its geom).
        self._latched_colours = {m.geom(BUTTON_CAP_GEOM).id: spec.button_pressed_rgba} if spec.button else None
        self._obj_q = qadr("object_free") if spec.object else -1
        # Static part of the environment state (presence flags and item poses).
        s = np.zeros(ENV_STATE_DIM, dtype=np.float32)
        for name in ("handle_drawer", "button", "button_drawer", "box"):
            p = getattr(spec, name)
            if p is not None:
                s[IDX[f"{name}_present"]] = 1.0
                s[IDX[f"{name}_x"]], s[IDX[f"{name}_y"]] = p.x, p.y
                if f"{name}_yaw" in IDX:
                    s[IDX[f"{name}_yaw"]] = p.yaw
        s[IDX["object_present"]] = 1.0 if spec.object else 0.0
        self._state_static = s
        if self.render_enabled:
            if self._renderer is None:
                from val_lerobot.sim.render import SceneRenderer

                self._renderer = SceneRenderer(model, self.image_size, self.image_size, CAMERA)
            else:
                self._renderer.set_model(model)

    # --- gymnasium API ---------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = options or {}
        scene_seed = options.get("scene_seed")
        if scene_seed is None:
            # A fixed-scene env stays in the scene it is in; one with none draws the next scene.
            scene_seed = self.scene.seed if self.fixed_scene is not None else self.draw_scene()
        if int(scene_seed) != self.scene.seed:
            self._load_scene(int(scene_seed))
        start = start_position(options.get("hand_offset"))
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[self._arm_qadr] = self._home
        if self._hd_q >= 0:
            d.qpos[self._hd_q] = self.scene.handle_drawer_opening
        d.mocap_pos[self._mocap] = start
        d.mocap_quat[self._mocap] = (1.0, 0.0, 0.0, 0.0)
        d.ctrl[self._finger_act] = arm.FINGER_TRAVEL
        mujoco.mj_forward(m, d)
        # Let contacts settle (and the weld pull the hand from the home pose to an offset start).
        mujoco.mj_step(m, d, nstep=SUBSTEPS if np.array_equal(start, EE_HOME) else START_SETTLE_STEPS * SUBSTEPS)
        mujoco.mj_kinematics(m, d)
        self._target = start.copy()
        self._steps = 0
        self._set_latch(False)
        obs = self._observe()
        self._tasks = possible_tasks(obs[ENV_OBS_ENV_STATE])
        return obs, self._info()

    def draw_scene(self) -> int:
        """A scene seed of `split` from the env's generator (reseeded by `reset(seed=...)`)."""
        return self.draw_scene_from(self.np_random)

    def draw_scene_from(self, rng: np.random.Generator) -> int:
        """A scene seed of `split` drawn from `rng`."""
        seeds = SPLITS[self.split]
        return int(seeds.start + rng.integers(len(seeds)))

    def step(self, action):
        a = np.asarray(action, dtype=np.float64).reshape(4)
        if not np.isfinite(a).all():
            raise ValueError(f"action must be finite, got {a}")
        # Plain floats for the 3-vector bookkeeping: this runs at every control step.
        dx, dy, dz, grip = (min(1.0, max(-1.0, v)) for v in a.tolist())
        ee = self._ee_xpos.tolist()
        start = self._target
        target = np.empty(3)
        for j, dv in enumerate((dx, dy, dz)):
            t = start[j] + dv * ACTION_SCALE
            t = min(max(t, ee[j] - MAX_LEAD), ee[j] + MAX_LEAD)  # no wind-up when blocked
            target[j] = min(max(t, _WS_LOW[j]), _WS_HIGH[j])
        ctrl = self._ctrl
        ctrl[self._finger_act0] = ctrl[self._finger_act1] = (1.0 - grip) * 0.5 * arm.FINGER_TRAVEL
        m, d, mocap, k = self.model, self.data, self._mocap_pos, SUBSTEPS // MOCAP_INCREMENTS
        delta = target - start
        for i in range(1, MOCAP_INCREMENTS + 1):
            mocap[:] = start + delta * min(1.0, i / MOCAP_RAMP)
            mujoco.mj_step(m, d, nstep=k)
        # mj_step leaves positions computed before its last integration: refresh them (cheap)
        # so the image, the end effector and the state vector describe the same instant.
        mujoco.mj_kinematics(m, d)
        self._target = target
        if self._btn_q >= 0 and not self._pressed and -self._qpos[self._btn_q] >= BUTTON_PRESS_DEPTH:
            # The press latches (the cap is held down and changes colour) and the drawer is driven open,
            # as the original env's button does.
            self._set_latch(True)
            if self._bd_act >= 0:
                ctrl[self._bd_act] = DRAWER_TRAVEL
        self._steps += 1
        obs = self._observe()
        truncated = self.max_episode_steps is not None and self._steps >= self.max_episode_steps
        return obs, 0.0, False, truncated, self._info()

    def render(self):
        return self._image.copy()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # --- observations ----------------------------------------------------------------------------
    def gripper_opening(self) -> float:
        q = self._qpos
        opening = (q[self._finger_q0] + q[self._finger_q1]) * (0.5 / arm.FINGER_TRAVEL)
        return min(1.0, max(0.0, float(opening)))

    def env_state(self) -> np.ndarray:
        """The ground-truth environment state vector (float32, layout `state.ENV_STATE_NAMES`)."""
        s = self._state_static.copy()
        q = self._qpos
        if self._hd_q >= 0:
            s[_I_HD_OPEN] = q[self._hd_q]
        if self._bd_q >= 0:
            s[_I_BD_OPEN] = q[self._bd_q]
        if self._btn_q >= 0:
            s[_I_BTN_DEPTH] = -q[self._btn_q]
            s[_I_BTN_PRESSED] = 1.0 if self._pressed else 0.0
        if self._obj_q >= 0:
            s[_I_OBJ : _I_OBJ + 7] = q[self._obj_q : self._obj_q + 7]
        return s

    def _observe(self) -> dict[str, np.ndarray]:
        state = np.empty(4, dtype=np.float32)
        state[:3] = self._ee_xpos
        state[3] = self.gripper_opening()
        if self._renderer is not None and self.render_enabled:
            recolour = self._latched_colours if self._pressed else None
            self._image = self._renderer.render(self.data, recolour)  # a new array each time
            image = self._image
        else:
            image = self._image.copy()
        return {ENV_OBS_IMAGE: image, ENV_OBS_STATE: state, ENV_OBS_ENV_STATE: self.env_state()}

    def _info(self) -> dict[str, Any]:
        return {"scene_seed": self.scene.seed, "split": self.scene.split, "tasks": list(self._tasks)}

    # --- item snapshots (analysis: undo a task's effect, re-render) -----------------------------
    def item_state(self) -> dict[str, Any]:
        """The current joint positions of every item present, plus the button latch, for `restore_items`."""
        q, out = self._qpos, {}
        for name, adr, n in (("handle_drawer", self._hd_q, 1), ("button_drawer", self._bd_q, 1),
                             ("button", self._btn_q, 1), ("object", self._obj_q, 7)):
            if adr >= 0:
                out[name] = q[adr : adr + n].copy()
        out["button_latched"] = self._pressed
        out["button_drawer_ctrl"] = float(self._ctrl[self._bd_act]) if self._bd_act >= 0 else 0.0
        return out

    def restore_items(self, saved: dict[str, Any], items) -> np.ndarray:
        """Put `items` (names of `sim/tasks.py: TASK_ITEMS`) back as in `saved` (an `item_state()`), leave
        the arm and everything else where it is, and return the re-rendered camera image (no physics runs)."""
        adrs = {"handle_drawer": (self._hd_q, 1), "button_drawer": (self._bd_q, 1), "button": (self._btn_q, 1),
                "object": (self._obj_q, 7)}
        for name in items:
            adr, n = adrs[name]
            if adr >= 0:
                self._qpos[adr : adr + n] = saved[name]
            if name == "button":
                self._set_latch(bool(saved["button_latched"]))
            if name == "button_drawer" and self._bd_act >= 0:
                self._ctrl[self._bd_act] = saved["button_drawer_ctrl"]
        mujoco.mj_kinematics(self.model, self.data)
        self._observe()
        return self._image.copy()

    def _set_latch(self, pressed: bool) -> None:
        """Latch (or release) the button: the cap's actuator holds it down (or up) and its colour follows."""
        self._pressed = pressed
        if self._btn_act >= 0:
            self._ctrl[self._btn_act] = -BUTTON_TRAVEL if pressed else 0.0

    # --- ground truth for scripted policies ------------------------------------------------------
    def privileged(self) -> Privileged:
        """Ground-truth positions for scripted policies ONLY."""
        spec, d = self.scene, self.data
        s = self.env_state()
        zero = np.zeros(3)

        def drawer(name, p):
            if p is None:
                return zero.copy(), 0.0, zero.copy(), zero.copy()
            opening = float(s[IDX[f"{name}_opening"]])
            base = np.array([p.x, p.y, 0.0])
            axis = _rot_z(p.yaw, (1.0, 0.0, 0.0))
            handle = base + _rot_z(p.yaw, (HANDLE_X + opening, 0.0, HANDLE_Z))
            interior = base + _rot_z(p.yaw, (DRAWER_FLOOR_X + opening, 0.0, DRAWER_FLOOR_TOP))
            return axis, opening, interior, handle

        hd_axis, hd_open, hd_in, handle = drawer("handle_drawer", spec.handle_drawer)
        bd_axis, bd_open, bd_in, _ = drawer("button_drawer", spec.button_drawer)
        if spec.button is not None:
            button = np.array([spec.button.x, spec.button.y, BUTTON_TOP - float(s[IDX["button_depth"]])])
        else:
            button = zero.copy()
        if spec.object is not None:
            from val_lerobot.sim.objects import geometry

            obj_pos = s[IDX["object_x"] : IDX["object_z"] + 1].astype(np.float64)
            obj_quat = s[IDX["object_qw"] : IDX["object_qz"] + 1].astype(np.float64)
            g = geometry(spec.object.geometry_id)
            obj_h, obj_grasp, obj_g = g.height, g.grasp_z, spec.object.geometry_id
        else:
            obj_pos, obj_quat, obj_h, obj_grasp, obj_g = zero.copy(), np.array([1.0, 0, 0, 0]), 0.0, 0.0, -1
        box = np.array([spec.box.x, spec.box.y, 0.006]) if spec.box else zero.copy()
        return Privileged(
            ee_pos=d.site_xpos[self._ee_sid].copy(),
            gripper=self.gripper_opening(),
            ee_target=self._target.copy(),
            object_present=spec.object is not None,
            object_pos=obj_pos,
            object_quat=obj_quat,
            object_height=float(obj_h),
            object_grasp_height=float(obj_grasp),
            object_geometry=int(obj_g),
            handle_drawer_present=spec.handle_drawer is not None,
            handle_pos=handle,
            handle_drawer_axis=hd_axis,
            handle_drawer_opening=hd_open,
            handle_drawer_interior=hd_in,
            button_present=spec.button is not None,
            button_pos=button,
            button_pressed=self._pressed,
            button_drawer_present=spec.button_drawer is not None,
            button_drawer_axis=bd_axis,
            button_drawer_opening=bd_open,
            button_drawer_interior=bd_in,
            box_present=spec.box is not None,
            box_centre=box,
            box_yaw=float(spec.box.yaw) if spec.box else 0.0,
        )
