"""Randomized scenes: `sample_scene(seed)` draws a `SceneSpec`; `compile_scene` turns it into MuJoCo.

A scene is the Sawyer arm on a table with up to five items, each present or absent by the seed:
a drawer opened by its handle, a second drawer opened by pressing a button, the button, a box
(an open tray), and one graspable object from the procedural geometry set. Items are placed by
rejection sampling of their footprints (circles on the table, including the space an opened
drawer sweeps), so they never overlap; their colours and orientations are drawn too.

World frame: the robot base is at the origin facing +x, the table top is the plane z = 0.
"""

from __future__ import annotations

import colorsys
import functools
import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from val_lerobot.sim import arm
from val_lerobot.sim.objects import geometry, geometry_mjcf
from val_lerobot.sim.splits import geometries_of, split_of

SCENE_VERSION = 1
"""Version of the scene's layout, camera and rendering; datasets record it, recipes refuse to mix versions."""

# --- timing ----------------------------------------------------------------------------------
TIMESTEP = 0.004
"""Physics timestep (s)."""
SUBSTEPS = 50
"""Physics steps per 5 Hz control step (50 x 4 ms = 0.2 s)."""

# --- workspace -------------------------------------------------------------------------------
WORKSPACE_LOW = np.array([0.38, -0.40, 0.02])
"""Lower bound of the end-effector target (x, y, z in m)."""
WORKSPACE_HIGH = np.array([0.88, 0.40, 0.30])
"""Upper bound of the end-effector target (x, y, z in m)."""
EE_HOME = np.array([0.55, 0.0, 0.20])
"""End-effector position at reset."""

# --- item dimensions (fixed; only pose and colour are randomized) ---------------------------
CABINET_HALF = 0.08
"""Half width and half depth of a drawer cabinet (m)."""
CABINET_HEIGHT = 0.10
DRAWER_TRAVEL = 0.12
"""How far a drawer slides out (m)."""
DRAWER_FLOOR_X = 0.004
"""x of the drawer floor centre in the cabinet frame (local +x is the opening direction)."""
DRAWER_FLOOR_TOP = 0.017
"""Height of the drawer floor's top surface (m)."""
DRAWER_INNER_HALF = (0.066, 0.060)
"""Half extents of the drawer's interior (along the slide axis, across it)."""
DRAWER_FRONT_X = 0.088
"""Outer face of the drawer's front plate along the slide axis (cabinet frame, drawer closed)."""
HANDLE_GAP = 0.04
"""Clearance between the drawer front and the handle bar (room for the fingers)."""
HANDLE_HALF_THICKNESS = 0.01
HANDLE_X = DRAWER_FRONT_X + HANDLE_GAP + HANDLE_HALF_THICKNESS
"""Handle bar centre along the slide axis, in the cabinet frame, drawer closed."""
HANDLE_Z = 0.055
BUTTON_TOP = 0.048
"""Height of the button's top face when up (m)."""
BUTTON_TRAVEL = 0.016
BUTTON_PRESS_DEPTH = 0.008
"""Depth (m) at which the button counts as pressed (the original env's button threshold)."""
BOX_HALF = 0.07
"""Outer half size of the box (m); its walls are BOX_WALL_HEIGHT tall."""
BOX_INNER_HALF = 0.062
BOX_WALL_HEIGHT = 0.037

ITEM_PROB = 0.75
"""Probability that each item exists in a scene."""
OBJECT_PROB = 0.8
DRAWER_START_OPEN_PROB = 0.3
"""Probability that the handle drawer starts (partly) open, so closing it is possible."""

_FOOTPRINTS = {"cabinet": 0.12, "drawer_sweep": 0.09, "button": 0.055, "box": 0.105, "object": 0.05}
_RANGES = {
    # centre x range, centre y range
    "cabinet": ((0.72, 0.82), (-0.30, 0.30)),
    "button": ((0.45, 0.80), (-0.34, 0.34)),
    "box": ((0.46, 0.74), (-0.30, 0.30)),
    "object": ((0.45, 0.72), (-0.28, 0.28)),
}


@dataclass(frozen=True)
class ItemPose:
    """Where an item stands on the table and what colour it is."""

    x: float
    y: float
    yaw: float
    """Rotation about z (rad). For drawers, the direction the drawer slides out."""
    rgba: tuple[float, float, float, float]


@dataclass(frozen=True)
class ObjectSpec:
    """The graspable object: geometry id, starting pose and colour."""

    geometry_id: int
    x: float
    y: float
    yaw: float
    rgba: tuple[float, float, float, float]


@dataclass(frozen=True)
class SceneSpec:
    """Everything that a scene seed decides. `None` means the item is absent."""

    seed: int
    split: str
    handle_drawer: ItemPose | None
    handle_drawer_opening: float
    """Initial opening of the handle drawer (m)."""
    button: ItemPose | None
    button_drawer: ItemPose | None
    box: ItemPose | None
    object: ObjectSpec | None
    table_rgba: tuple[float, float, float, float] = field(default=(0.55, 0.45, 0.35, 1.0))

    @property
    def items(self) -> list[str]:
        """Names of the items present."""
        names = ["handle_drawer", "button", "button_drawer", "box", "object"]
        return [n for n in names if getattr(self, n) is not None]


def _colour(rng: np.random.Generator) -> tuple[float, float, float, float]:
    h = float(rng.uniform(0, 1))
    s = float(rng.uniform(0.45, 0.9))
    v = float(rng.uniform(0.45, 0.95))
    r, g, b = colorsys.hsv_to_rgb(h, s, v)
    return (round(r, 4), round(g, 4), round(b, 4), 1.0)


def _circles(kind: str, x: float, y: float, yaw: float) -> list[tuple[float, float, float]]:
    """Footprint circles (cx, cy, r) of an item."""
    if kind == "cabinet":
        d = np.array([math.cos(yaw), math.sin(yaw)])
        sx, sy = np.array([x, y]) + d * (CABINET_HALF + 0.1)
        return [(x, y, _FOOTPRINTS["cabinet"]), (float(sx), float(sy), _FOOTPRINTS["drawer_sweep"])]
    return [(x, y, _FOOTPRINTS[kind])]


def _fits(circles, placed) -> bool:
    for cx, cy, r in circles:
        for px, py, pr in placed:
            if (cx - px) ** 2 + (cy - py) ** 2 < (r + pr) ** 2:
                return False
    return True


def _place(rng, kind: str, placed: list, yaw_fn, tries: int = 60):
    (x0, x1), (y0, y1) = _RANGES[kind]
    for _ in range(tries):
        x, y = float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1))
        yaw = float(yaw_fn())
        c = _circles(kind, x, y, yaw)
        if _fits(c, placed):
            placed.extend(c)
            return x, y, yaw
    return None


def sample_scene(seed: int) -> SceneSpec:
    """The scene of an integer seed (deterministic; no MuJoCo involved, cheap)."""
    seed = int(seed)
    split = split_of(seed)
    rng = np.random.default_rng(np.random.SeedSequence([0x5CE4E, seed]))
    # Draw every random number in a fixed order whatever exists, so one item's
    # presence never shifts another item's draw.
    present = {k: bool(rng.uniform() < p) for k, p in
               [("handle_drawer", ITEM_PROB), ("button", ITEM_PROB), ("button_drawer", ITEM_PROB),
                ("box", ITEM_PROB), ("object", OBJECT_PROB)]}
    present["button_drawer"] &= present["button"]
    # Every scene affords a task; a button without its drawer affords none (tasks.py, press_button).
    if not (present["handle_drawer"] or present["button_drawer"] or present["object"]):
        present["object"] = True
    colours = {k: _colour(rng) for k in ["handle_drawer", "button", "button_drawer", "box", "object"]}
    geoms = geometries_of(split)
    geometry_id = int(geoms[int(rng.integers(len(geoms)))])
    start_open = bool(rng.uniform() < DRAWER_START_OPEN_PROB)
    opening = float(rng.uniform(0.08, DRAWER_TRAVEL)) if start_open else 0.0

    place_rng = np.random.default_rng(np.random.SeedSequence([0x91ACE, seed]))
    placed: list = []

    def facing_robot():
        return math.pi + place_rng.uniform(-0.35, 0.35)

    def any_yaw():
        return place_rng.uniform(-math.pi, math.pi)

    out: dict = {}
    for name, kind, yaw_fn in [
        ("handle_drawer", "cabinet", facing_robot),
        ("button_drawer", "cabinet", facing_robot),
        ("box", "box", any_yaw),
        ("button", "button", any_yaw),
        ("object", "object", any_yaw),
    ]:
        pose = _place(place_rng, kind, placed, yaw_fn) if present[name] else None
        out[name] = None if pose is None else pose
    if out["button"] is None:
        out["button_drawer"] = None
    obj = None
    if out["object"] is not None:
        x, y, yaw = out["object"]
        obj = ObjectSpec(geometry_id, x, y, yaw, colours["object"])

    def pose(name):
        p = out[name]
        return None if p is None else ItemPose(p[0], p[1], p[2], colours[name])

    return SceneSpec(
        seed=seed,
        split=split,
        handle_drawer=pose("handle_drawer"),
        handle_drawer_opening=opening if out["handle_drawer"] is not None else 0.0,
        button=pose("button"),
        button_drawer=pose("button_drawer"),
        box=pose("box"),
        object=obj,
    )


# --- MJCF assembly -----------------------------------------------------------------------------


def _f(v) -> str:
    return " ".join(f"{float(x):.6g}" for x in v)


def _rgba(c) -> str:
    return _f(c)


def _yaw_quat(yaw: float) -> str:
    return f"{math.cos(yaw / 2):.6g} 0 0 {math.sin(yaw / 2):.6g}"


def _box(pos, half, rgba, extra="") -> str:
    return f'<geom type="box" pos="{_f(pos)}" size="{_f(half)}" rgba="{_rgba(rgba)}" {extra}/>'


def _cabinet(name: str, p: ItemPose, with_handle: bool) -> str:
    """A cabinet shell (static) with a drawer on a slide joint along local +x."""
    h, c = CABINET_HALF, p.rgba
    shade = tuple(0.8 * v for v in c[:3]) + (1.0,)
    g = [
        f'<body name="{name}" pos="{p.x:.6g} {p.y:.6g} 0" quat="{_yaw_quat(p.yaw)}">',
        _box((0, 0, 0.005), (h, h, 0.005), shade),
        _box((0, 0, CABINET_HEIGHT - 0.005), (h, h, 0.005), shade),
        _box((0, h - 0.004, 0.05), (h, 0.004, 0.04), shade),
        _box((0, -(h - 0.004), 0.05), (h, 0.004, 0.04), shade),
        _box((-(h - 0.004), 0, 0.05), (0.004, h - 0.008, 0.04), shade),
        f'<body name="{name}_drawer">',
        '<inertial pos="0 0 0.04" mass="0.4" diaginertia="0.002 0.002 0.002"/>',
        f'<joint name="{name}_slide" type="slide" axis="1 0 0" range="0 {DRAWER_TRAVEL}" damping="4" '
        f'frictionloss="0.3" armature="0.05" solreflimit="0.008 1" solimplimit="0.99 0.999 0.001"/>',
        _box((DRAWER_FLOOR_X, 0, 0.014), (0.072, 0.066, 0.003), c),
        _box((DRAWER_FLOOR_X, 0.064, 0.04), (0.072, 0.003, 0.023), c),
        _box((DRAWER_FLOOR_X, -0.064, 0.04), (0.072, 0.003, 0.023), c),
        _box((-0.066, 0, 0.04), (0.003, 0.061, 0.023), c),
        _box((0.083, 0, 0.05), (0.005, 0.078, 0.042), c),
    ]
    if with_handle:
        post_len = (HANDLE_X - DRAWER_FRONT_X) / 2
        post_x = DRAWER_FRONT_X + post_len
        dark = (0.2, 0.2, 0.22, 1.0)
        g += [
            _box((post_x, 0.04, HANDLE_Z), (post_len, 0.005, 0.005), dark),
            _box((post_x, -0.04, HANDLE_Z), (post_len, 0.005, 0.005), dark),
            f'<geom name="{name}_handle" type="box" pos="{HANDLE_X:.6g} 0 {HANDLE_Z}" size="{HANDLE_HALF_THICKNESS} 0.05 0.008" '
            f'rgba="{_rgba(dark)}" friction="1.2 0.02 0.001"/>',
        ]
    g += ["</body>", "</body>"]
    return "\n".join(g)


def _button(p: ItemPose) -> str:
    base_h = 0.015
    cap_half = 0.008
    cap_z0 = BUTTON_TOP - 2 * cap_half  # cap body origin at the cap's bottom face
    base_rgba = (0.25, 0.25, 0.28, 1.0)
    return f"""
    <body name="button" pos="{p.x:.6g} {p.y:.6g} 0" quat="{_yaw_quat(p.yaw)}">
      {_box((0, 0, base_h), (0.035, 0.035, base_h), base_rgba)}
      <body name="button_cap" pos="0 0 {cap_z0:.6g}" gravcomp="1">
        <inertial pos="0 0 {cap_half}" mass="0.02" diaginertia="1e-5 1e-5 1e-5"/>
        <joint name="button_slide" type="slide" axis="0 0 1" range="-{BUTTON_TRAVEL} 0" stiffness="300"
               springref="0" damping="3"/>
        <geom type="cylinder" pos="0 0 {cap_half}" size="0.022 {cap_half}" rgba="{_rgba(p.rgba)}"/>
      </body>
    </body>"""


def _tray(p: ItemPose) -> str:
    h, t, wh = BOX_HALF, 0.004, BOX_WALL_HEIGHT
    c = p.rgba
    return "\n".join(
        [
            f'<body name="box" pos="{p.x:.6g} {p.y:.6g} 0" quat="{_yaw_quat(p.yaw)}">',
            _box((0, 0, 0.003), (h, h, 0.003), c),
            _box((h - t, 0, wh / 2), (t, h, wh / 2), c),
            _box((-(h - t), 0, wh / 2), (t, h, wh / 2), c),
            _box((0, h - t, wh / 2), (h - 2 * t, t, wh / 2), c),
            _box((0, -(h - t), wh / 2), (h - 2 * t, t, wh / 2), c),
            "</body>",
        ]
    )


def _object(o: ObjectSpec) -> str:
    g = geometry(o.geometry_id)
    return (
        f'<body name="object" pos="{o.x:.6g} {o.y:.6g} 0.0005" quat="{_yaw_quat(o.yaw)}">'
        f'<freejoint name="object_free"/>{geometry_mjcf(g, o.rgba)}</body>'
    )


def _camera_xyaxes(pos, target) -> str:
    pos, target = np.asarray(pos, float), np.asarray(target, float)
    f = target - pos
    f /= np.linalg.norm(f)
    right = np.cross(f, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, f)
    return _f(np.concatenate([right, up]))


# Note: not the original scene's viewpoint (docs/paper_deviations.md, "camera").
CAMERA_POS = (0.63, -0.62, 0.85)
"""Scene camera: from the robot's right side, looking across the table (drawers slide sideways in view)."""
CAMERA_TARGET = (0.63, 0.03, 0.0)
CAMERA_FOVY = 48.0


def scene_mjcf(spec: SceneSpec, framebuffer: int = 256) -> str:
    """The MJCF document of a scene."""
    from val_lerobot.constants import CAMERA

    items = []
    if spec.handle_drawer is not None:
        items.append(_cabinet("handle_drawer", spec.handle_drawer, with_handle=True))
    if spec.button_drawer is not None:
        items.append(_cabinet("button_drawer", spec.button_drawer, with_handle=False))
    if spec.button is not None:
        items.append(_button(spec.button))
    if spec.box is not None:
        items.append(_tray(spec.box))
    if spec.object is not None:
        items.append(_object(spec.object))
    actuators = ""
    if spec.button_drawer is not None:
        actuators = (
            '<actuator><position name="button_drawer_act" joint="button_drawer_slide" kp="60" '
            f'ctrlrange="0 {DRAWER_TRAVEL}" forcerange="-8 8"/></actuator>'
        )
    # Cabinets are static (welded to the world), so MuJoCo's parent-child filter does not
    # apply to them and their own drawers: exclude those pairs explicitly.
    excludes = "".join(
        f'<exclude body1="{n}" body2="{n}_drawer"/>'
        for n in ("handle_drawer", "button_drawer")
        if getattr(spec, n) is not None
    )
    fb = max(int(framebuffer), 64)
    return f"""<mujoco model="val_sawyer_scene_{spec.seed}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{TIMESTEP}" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <visual>
    <quality shadowsize="0" offsamples="0" numslices="8" numstacks="3" numquads="1"/>
    <global offwidth="{fb}" offheight="{fb}"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
  </visual>
  <default>
    <geom solref="0.005 1" friction="1 0.01 0.001"/>
    {arm.arm_defaults()}
    <default class="object">
      <geom condim="4" friction="1.2 0.02 0.001" solref="0.005 1"/>
    </default>
  </default>
  <worldbody>
    <light directional="true" pos="0.6 0 2" dir="0 0 -1" castshadow="false" diffuse="0.4 0.4 0.4"/>
    <geom name="floor" type="plane" pos="0 0 -0.75" size="3 3 0.1" rgba="0.35 0.37 0.4 1"/>
    <geom name="table" type="box" pos="0.6 0 -0.02" size="0.45 0.6 0.02" rgba="{_rgba(spec.table_rgba)}"/>
    <geom name="pedestal" type="cylinder" pos="0 0 -0.375" size="0.12 0.375" rgba="0.15 0.15 0.15 1"
          contype="0" conaffinity="0"/>
    <camera name="{CAMERA}" pos="{_f(CAMERA_POS)}" xyaxes="{_camera_xyaxes(CAMERA_POS, CAMERA_TARGET)}"
            fovy="{CAMERA_FOVY}"/>
    {arm.arm_body()}
    {arm.mocap_body(EE_HOME)}
    {"".join(items)}
  </worldbody>
  {arm.arm_extras()}
  <contact>{excludes}</contact>
  {actuators}
</mujoco>
"""


@functools.lru_cache(maxsize=32)
def _compile_cached(spec: SceneSpec, framebuffer: int) -> mujoco.MjModel:
    model = mujoco.MjModel.from_xml_string(scene_mjcf(spec, framebuffer))
    # Rendering at ~1 ms per 48x48 frame needs these off (shadows, MSAA, reflections).
    model.vis.quality.shadowsize = 0
    model.vis.quality.offsamples = 0
    model.light_castshadow[:] = 0
    model.mat_reflectance[:] = 0
    home = home_arm_qpos(model)
    arm_qadr = [model.jnt_qposadr[model.joint(n).id] for n in arm.ARM_JOINTS]
    # Springs pull towards the home posture (not qpos0: MuJoCo measures hinge angles from qpos0).
    model.qpos_spring[arm_qadr] = home
    return model


def compile_scene(spec: SceneSpec, framebuffer: int = 256) -> mujoco.MjModel:
    """The compiled MuJoCo model of a scene (cached per spec; treat it as read-only)."""
    return _compile_cached(spec, int(framebuffer))


_HOME: np.ndarray | None = None


def home_arm_qpos(model: mujoco.MjModel) -> np.ndarray:
    """Arm joint angles putting the end effector at EE_HOME pointing down (IK, computed once)."""
    global _HOME
    if _HOME is None:
        _HOME = arm.solve_ik(model, EE_HOME, arm.HOME_GUESS)
    return _HOME.copy()
