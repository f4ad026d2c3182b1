"""Randomized scenes: `sample_scene(seed)` draws a `SceneSpec`; `compile_scene` turns it into MuJoCo.

Scene version 4. The Sawyer arm stands on a table with a structured layout, randomised within
its structure by the seed:

- a back row of three columns side by side (across the robot's view, y), near the robot, whose order
  is drawn: the handle drawer's cabinet, the button drawer's cabinet with its latching button on
  top, and the box (an open tray). Each is present or absent by the seed. Drawers slide out
  towards the camera (+x), away from the robot;
- one graspable object from the procedural geometry set, in front of the back row (towards the
  camera), never where a drawer sweeps.

Column positions, yaws and colours are jittered per seed; every scene affords at least three
tasks (the object is always there, and at least two of the three back-row items are). The palette
makes what a task changes stand out from the table: a near-black table, saturated cabinets, box
walls and buttons, white drawer fronts, a dark box floor and a pale object. The camera
looks down at the workspace from the far side of the table (elevation about 64 degrees), so the
hand workspace fills the 48x48 image at about 1 cm per pixel, and the arm's home pose is above the
back row, outside the view.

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
from val_lerobot.sim.objects import MAX_FOOTPRINT_RADIUS, geometry, geometry_mjcf
from val_lerobot.sim.splits import geometries_of, split_of

SCENE_VERSION = 4
"""Version of the scene's layout, camera and rendering; datasets record it and recipes refuse a prior of
another version. 1: the scene before the layout and camera were rebuilt (items anywhere on a wide
table, a side camera at about 2 cm per pixel, no anti-aliasing); 2: this layout and camera on a brown
table, the whole arm drawn in red and dark grey; 3: a dark grey table, brighter items, the camera
drawing only the hand; 4: this one (a near-black table, white drawer fronts, a dark box floor, pale
and larger objects: each task's effect changes the image more against one control step of the hand,
whose contrast to the table stays version 3's)."""

# --- timing ----------------------------------------------------------------------------------
TIMESTEP = 0.004
"""Physics timestep (s)."""
SUBSTEPS = 50
"""Physics steps per 5 Hz control step (50 x 4 ms = 0.2 s)."""

# --- workspace -------------------------------------------------------------------------------
WORKSPACE_LOW = np.array([0.42, -0.22, 0.02])
"""Lower bound of the end-effector target (x, y, z in m): what the items need."""
WORKSPACE_HIGH = np.array([0.84, 0.22, 0.28])
"""Upper bound of the end-effector target (x, y, z in m)."""
EE_HOME = np.array([0.44, 0.0, 0.26])
"""End-effector position at reset: above the back row, outside the camera's view."""

# --- palette ------------------------------------------------------------------------------------
TABLE_RGBA = (0.03, 0.03, 0.035, 1.0)
"""The table: near black, so that every item, and every change to one, stands out from it."""
DRAWER_FRONT_RGBA = (0.95, 0.95, 0.95, 1.0)
"""Every drawer's front panel: white against the drawer's coloured floor and cabinet, so that opening
or closing a drawer moves a bright edge across the image, not one colour over itself."""
BOX_FLOOR_RGBA = (0.05, 0.05, 0.06, 1.0)
"""The box's floor (its walls take the box's colour): dark, so that the pale object shows inside it."""

# --- item dimensions (fixed; only pose and colour are randomized) ---------------------------
CABINET_HALF = 0.08
"""Half depth of a drawer cabinet along its drawer's slide axis (m)."""
CABINET_HALF_WIDTH = 0.065
"""Half width of a drawer cabinet across its slide axis (m)."""
CABINET_HEIGHT = 0.10
DRAWER_TRAVEL = 0.12
"""How far a drawer slides out (m)."""
DRAWER_FLOOR_X = 0.004
"""x of the drawer floor centre in the cabinet frame (local +x is the opening direction)."""
DRAWER_FLOOR_TOP = 0.017
"""Height of the drawer floor's top surface (m)."""
DRAWER_INNER_HALF = (0.066, CABINET_HALF_WIDTH - 0.02)
"""Half extents of the drawer's interior (along the slide axis, across it)."""
DRAWER_FRONT_X = 0.088
"""Outer face of the drawer's front plate along the slide axis (cabinet frame, drawer closed)."""
HANDLE_GAP = 0.04
"""Clearance between the drawer front and the handle bar (room for the fingers)."""
HANDLE_HALF_THICKNESS = 0.01
HANDLE_X = DRAWER_FRONT_X + HANDLE_GAP + HANDLE_HALF_THICKNESS
"""Handle bar centre along the slide axis, in the cabinet frame, drawer closed."""
HANDLE_Z = 0.055
BUTTON_CAP_RADIUS = 0.035
"""Radius of the button's cap (m): its top is about 30 pixels of the 48x48 image."""
BUTTON_TOP = CABINET_HEIGHT + 0.028
"""Height of the button's top face when up (m); the button stands on its drawer's cabinet."""
BUTTON_TRAVEL = 0.016
BUTTON_PRESS_DEPTH = 0.008
"""Depth (m) at which the button counts as pressed (the original env's button threshold)."""
BOX_HALF = 0.06
"""Outer half size of the box (m); its walls are BOX_WALL_HEIGHT tall."""
BOX_INNER_HALF = 0.052
BOX_WALL_HEIGHT = 0.037

ITEM_PROB = 0.8
"""Probability that each back-row item (handle drawer, button drawer with its button, box) exists."""
DRAWER_START_OPEN_PROB = 0.3
"""Probability that the handle drawer starts (partly) open, so closing it is possible."""

BACK_ROW_X = (0.465, 0.49)
"""Range of the back row's centre x (m)."""
COLUMN_PITCH = 0.145
"""Distance between the centres of neighbouring back-row columns (m)."""
COLUMN_JITTER = 0.003
"""Per-column jitter of the centre across the row (m)."""
CABINET_YAW = 0.03
"""Cabinets face the camera (+x) within +-this (rad)."""
BOX_YAW = 0.1
"""The box is square to the row within +-this (rad)."""
OBJECT_RANGE = ((0.62, 0.75), (-0.16, 0.16))
"""Where the object may start (centre x range, y range)."""
SWEEP_CLEARANCE = 0.01
"""Extra room the object keeps from a drawer's sweep band (m)."""

_ITEMS = ("handle_drawer", "button_drawer", "box")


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
    """The button, on top of its drawer's cabinet (present exactly when button_drawer is)."""
    button_drawer: ItemPose | None
    box: ItemPose | None
    object: ObjectSpec | None
    button_pressed_rgba: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    """Colour of the button's cap once pressed (latched)."""
    table_rgba: tuple[float, float, float, float] = field(default=TABLE_RGBA)

    @property
    def items(self) -> list[str]:
        """Names of the items present."""
        names = ["handle_drawer", "button", "button_drawer", "box", "object"]
        return [n for n in names if getattr(self, n) is not None]


ITEM_SATURATION = (0.6, 1.0)
"""Range of an item colour's saturation."""
ITEM_VALUE = (0.65, 1.0)
"""Range of an item colour's value: bright items on a dark table, so that their changes stand out."""


def _hsv_rgba(h: float, s: float, v: float) -> tuple[float, float, float, float]:
    r, g, b = colorsys.hsv_to_rgb(h, s, v)
    return (round(r, 4), round(g, 4), round(b, 4), 1.0)


def _colour(rng: np.random.Generator) -> tuple[float, float, float, float]:
    h = float(rng.uniform(0, 1))
    s = float(rng.uniform(*ITEM_SATURATION))
    v = float(rng.uniform(*ITEM_VALUE))
    return _hsv_rgba(h, s, v)


def object_colour(rgba) -> tuple[float, float, float, float]:
    """The object's colour from an item colour: the same hue, paler (the item saturation range mapped to
    0.25-0.55) and bright (value 0.90-1.0), so that it stands out from the near-black table, the box's dark
    floor, a drawer's saturated floor and the grey hand alike."""
    h, s, v = colorsys.rgb_to_hsv(*rgba[:3])
    return _hsv_rgba(h, 0.25 + (s - ITEM_SATURATION[0]) * 0.75, 0.9 + (v - ITEM_VALUE[0]) * 0.28)


def pressed_colour(rgba) -> tuple[float, float, float, float]:
    """The latched button's colour: the opposite hue, with the brightness flipped (dark <-> bright)."""
    h, s, v = colorsys.rgb_to_hsv(*rgba[:3])
    return _hsv_rgba((h + 0.5) % 1.0, max(s, 0.6), 0.3 if v > 0.7 else 1.0)


def _in_sweep(x: float, y: float, cabinet: ItemPose, margin: float) -> bool:
    """Whether a point is within `margin` of the band a cabinet's drawer and handle sweep when open."""
    c, s = math.cos(cabinet.yaw), math.sin(cabinet.yaw)
    lx = c * (x - cabinet.x) + s * (y - cabinet.y)
    ly = -s * (x - cabinet.x) + c * (y - cabinet.y)
    reach = HANDLE_X + DRAWER_TRAVEL + HANDLE_HALF_THICKNESS
    return -CABINET_HALF - margin <= lx <= reach + margin and abs(ly) <= CABINET_HALF_WIDTH + margin


def sample_scene(seed: int) -> SceneSpec:
    """The scene of an integer seed (deterministic; no MuJoCo involved, cheap)."""
    seed = int(seed)
    split = split_of(seed)
    rng = np.random.default_rng(np.random.SeedSequence([0x5CE4E2, seed]))
    # Draw every random number in a fixed order whatever exists, so one item's
    # presence never shifts another item's draw.
    present = {k: bool(rng.uniform() < ITEM_PROB) for k in _ITEMS}
    # At least two back-row items, so that every scene affords three tasks (with lift_object).
    for k in _ITEMS:
        if sum(present.values()) < 2:
            present[k] = True
    colours = {k: _colour(rng) for k in ["handle_drawer", "button", "button_drawer", "box", "object"]}
    colours["object"] = object_colour(colours["object"])
    geoms = geometries_of(split)
    geometry_id = int(geoms[int(rng.integers(len(geoms)))])
    start_open = bool(rng.uniform() < DRAWER_START_OPEN_PROB)
    opening = float(rng.uniform(0.08, DRAWER_TRAVEL)) if start_open else 0.0

    place = np.random.default_rng(np.random.SeedSequence([0x91ACE2, seed]))
    columns = place.permutation(3)  # column of handle drawer, button drawer, box
    row_x = float(place.uniform(*BACK_ROW_X))
    poses: dict[str, ItemPose | None] = {}
    for k, col in zip(_ITEMS, columns):
        x = row_x + float(place.uniform(-COLUMN_JITTER, COLUMN_JITTER))
        y = (int(col) - 1) * COLUMN_PITCH + float(place.uniform(-COLUMN_JITTER, COLUMN_JITTER))
        yaw = float(place.uniform(-BOX_YAW, BOX_YAW) if k == "box" else place.uniform(-CABINET_YAW, CABINET_YAW))
        poses[k] = ItemPose(x, y, yaw, colours[k]) if present[k] else None
    cabinets = [p for p in (poses["handle_drawer"], poses["button_drawer"]) if p is not None]
    (x0, x1), (y0, y1) = OBJECT_RANGE
    margin = MAX_FOOTPRINT_RADIUS + SWEEP_CLEARANCE
    obj_xy = None
    for _ in range(100):
        x, y = float(place.uniform(x0, x1)), float(place.uniform(y0, y1))
        if not any(_in_sweep(x, y, c, margin) for c in cabinets):
            obj_xy = (x, y)
            break
    if obj_xy is None:  # cannot happen with at most two cabinets in three columns; kept as a guard
        raise RuntimeError(f"scene {seed}: no room for the object")
    obj = ObjectSpec(geometry_id, obj_xy[0], obj_xy[1], float(place.uniform(-math.pi, math.pi)), colours["object"])
    bd = poses["button_drawer"]
    button = None if bd is None else ItemPose(bd.x, bd.y, bd.yaw, colours["button"])
    return SceneSpec(
        seed=seed,
        split=split,
        handle_drawer=poses["handle_drawer"],
        handle_drawer_opening=opening if poses["handle_drawer"] is not None else 0.0,
        button=button,
        button_drawer=bd,
        box=poses["box"],
        object=obj,
        button_pressed_rgba=pressed_colour(colours["button"]),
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
    h, w, c = CABINET_HALF, CABINET_HALF_WIDTH, p.rgba
    shade = tuple(0.8 * v for v in c[:3]) + (1.0,)
    g = [
        f'<body name="{name}" pos="{p.x:.6g} {p.y:.6g} 0" quat="{_yaw_quat(p.yaw)}">',
        _box((0, 0, 0.005), (h, w, 0.005), shade),
        _box((0, 0, CABINET_HEIGHT - 0.005), (h, w, 0.005), shade),
        _box((0, w - 0.004, 0.05), (h, 0.004, 0.04), shade),
        _box((0, -(w - 0.004), 0.05), (h, 0.004, 0.04), shade),
        _box((-(h - 0.004), 0, 0.05), (0.004, w - 0.008, 0.04), shade),
        f'<body name="{name}_drawer">',
        '<inertial pos="0 0 0.04" mass="0.4" diaginertia="0.002 0.002 0.002"/>',
        f'<joint name="{name}_slide" type="slide" axis="1 0 0" range="0 {DRAWER_TRAVEL}" damping="4" '
        f'frictionloss="0.3" armature="0.05" solreflimit="0.008 1" solimplimit="0.99 0.999 0.001"/>',
        _box((DRAWER_FLOOR_X, 0, 0.014), (0.072, w - 0.014, 0.003), c),
        _box((DRAWER_FLOOR_X, w - 0.016, 0.04), (0.072, 0.003, 0.023), c),
        _box((DRAWER_FLOOR_X, -(w - 0.016), 0.04), (0.072, 0.003, 0.023), c),
        _box((-0.066, 0, 0.04), (0.003, w - 0.019, 0.023), c),
        _box((0.083, 0, 0.05), (0.005, w - 0.002, 0.042), DRAWER_FRONT_RGBA),
    ]
    if with_handle:
        post_len = (HANDLE_X - DRAWER_FRONT_X) / 2
        post_x = DRAWER_FRONT_X + post_len
        dark = (0.2, 0.2, 0.22, 1.0)
        g += [
            _box((post_x, w - 0.03, HANDLE_Z), (post_len, 0.005, 0.005), dark),
            _box((post_x, -(w - 0.03), HANDLE_Z), (post_len, 0.005, 0.005), dark),
            f'<geom name="{name}_handle" type="box" pos="{HANDLE_X:.6g} 0 {HANDLE_Z}" size="{HANDLE_HALF_THICKNESS} {w - 0.02:.6g} 0.008" '
            f'rgba="{_rgba(dark)}" friction="1.2 0.02 0.001"/>',
        ]
    g += ["</body>", "</body>"]
    return "\n".join(g)


BUTTON_CAP_GEOM = "button_cap"
"""Name of the cap's geom (the renderer recolours it once the button latches)."""


def _button(p: ItemPose) -> str:
    """A latching push button standing on its drawer's cabinet: a dark collar and a wide cap on a slide
    joint held up by a position actuator (a spring); the env moves the actuator's target down once the
    cap is pressed BUTTON_PRESS_DEPTH deep, so the cap stays down (the latch)."""
    base_h = 0.004
    cap_half = 0.01
    cap_z0 = BUTTON_TOP - CABINET_HEIGHT - 2 * cap_half  # cap body origin at the cap's bottom face
    base_rgba = (0.2, 0.2, 0.22, 1.0)
    return f"""
    <body name="button" pos="{p.x:.6g} {p.y:.6g} {CABINET_HEIGHT}" quat="{_yaw_quat(p.yaw)}">
      <geom type="cylinder" pos="0 0 {base_h}" size="{BUTTON_CAP_RADIUS + 0.008} {base_h}" rgba="{_rgba(base_rgba)}"/>
      <body name="button_cap" pos="0 0 {cap_z0:.6g}" gravcomp="1">
        <inertial pos="0 0 {cap_half}" mass="0.02" diaginertia="1e-5 1e-5 1e-5"/>
        <joint name="button_slide" type="slide" axis="0 0 1" range="-{BUTTON_TRAVEL} 0" damping="3"/>
        <geom name="{BUTTON_CAP_GEOM}" type="cylinder" pos="0 0 {cap_half}" size="{BUTTON_CAP_RADIUS} {cap_half}"
              rgba="{_rgba(p.rgba)}"/>
      </body>
    </body>"""


def _tray(p: ItemPose) -> str:
    h, t, wh = BOX_HALF, 0.004, BOX_WALL_HEIGHT
    c = p.rgba
    return "\n".join(
        [
            f'<body name="box" pos="{p.x:.6g} {p.y:.6g} 0" quat="{_yaw_quat(p.yaw)}">',
            _box((0, 0, 0.003), (h, h, 0.003), BOX_FLOOR_RGBA),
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


CAMERA_TARGET = (0.57, 0.0, 0.0)
"""Point the scene camera looks at: the workspace centre on the table."""
CAMERA_ELEVATION = 64.0
"""Angle of the camera's view below the horizon (degrees); it looks from the far side of the table (+x)
back towards the robot, so the arm reaches into the image from its top edge."""
CAMERA_DISTANCE = 0.54
"""Distance from the camera to its target (m)."""
CAMERA_FOVY = 47.0
"""Vertical field of view (degrees): about 1 cm per pixel at the target in a 48x48 image."""
CAMERA_POS = (
    CAMERA_TARGET[0] + CAMERA_DISTANCE * math.cos(math.radians(CAMERA_ELEVATION)),
    CAMERA_TARGET[1],
    CAMERA_TARGET[2] + CAMERA_DISTANCE * math.sin(math.radians(CAMERA_ELEVATION)),
)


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
            f'ctrlrange="0 {DRAWER_TRAVEL}" forcerange="-8 8"/>'
            f'<position name="button_act" joint="button_slide" kp="300" ctrlrange="-{BUTTON_TRAVEL} 0"/></actuator>'
        )
    # Cabinets are static (welded to the world), so MuJoCo's parent-child filter does not
    # apply to them and their own drawers: exclude those pairs explicitly.
    excludes = "".join(
        f'<exclude body1="{n}" body2="{n}_drawer"/>'
        for n in ("handle_drawer", "button_drawer")
        if getattr(spec, n) is not None
    )
    if spec.button is not None:
        # The cap sinks into its collar and the cabinet's top when pressed: neither may hold it up.
        excludes += '<exclude body1="button" body2="button_cap"/><exclude body1="button_drawer" body2="button_cap"/>'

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
