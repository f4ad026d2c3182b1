"""Offscreen rendering of the scene camera: one GL context per env, reused across scenes.

A thin replacement for `mujoco.Renderer` that (1) keeps its GL context when the env switches to
another scene's model (only the model-dependent MjrContext and MjvScene are rebuilt), and (2)
reads pixels into a preallocated buffer. Shadows, MSAA and reflections are switched off in the
model itself (`scene.compile_scene`).
"""

from __future__ import annotations

import os

import mujoco
import numpy as np


def _gl_context_cls():
    """The GL context class of the backend named by MUJOCO_GL (val_lerobot sets egl when unset).

    Chosen here rather than through `mujoco.gl_context`, which fixes its backend when mujoco is
    first imported: a script that imports mujoco before val_lerobot would otherwise get glfw.
    """
    backend = os.environ.get("MUJOCO_GL", "egl").lower()
    if backend == "egl":
        from mujoco.egl import GLContext
    elif backend == "osmesa":
        from mujoco.osmesa import GLContext
    elif backend == "glfw":
        from mujoco.glfw import GLContext
    else:
        raise RuntimeError(f"MUJOCO_GL={backend!r}: expected egl, osmesa or glfw")
    return GLContext


SUPERSAMPLE = 2
"""Anti-aliasing: the camera renders SUPERSAMPLE times the image size per side and each output pixel is
the mean of its SUPERSAMPLE x SUPERSAMPLE block (area downsampling), so sub-pixel motions change pixels
smoothly."""


class SceneRenderer:
    """Renders one fixed camera of a model to uint8 (H, W, 3), anti-aliased by supersampling.

    Args:
        model: the scene model (its offscreen framebuffer must be at least supersample x height x width).
        height, width: image size in pixels.
        camera: name of the model camera to render.
        supersample: render this many times larger per side and area-downsample (1: no anti-aliasing).
    """

    def __init__(self, model: mujoco.MjModel, height: int, width: int, camera: str, supersample: int = SUPERSAMPLE):
        self.height, self.width, self.camera = int(height), int(width), camera
        self.supersample = int(supersample)
        if self.supersample < 1:
            raise ValueError(f"supersample must be >= 1, got {supersample}")
        self._rh, self._rw = self.height * self.supersample, self.width * self.supersample
        self._gl = _gl_context_cls()(self._rw, self._rh)
        self._gl.make_current()
        self._con: mujoco.MjrContext | None = None
        self._rect = mujoco.MjrRect(0, 0, self._rw, self._rh)
        self._opt = mujoco.MjvOption()
        self._pert = mujoco.MjvPerturb()
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._buf = np.empty((self._rh, self._rw, 3), dtype=np.uint8)
        self._geom_index: dict[int, int] = {}
        self._model: mujoco.MjModel | None = None
        self.set_model(model)

    def set_model(self, model: mujoco.MjModel) -> None:
        """Switch to another model (a new scene)."""
        if model is self._model:
            return
        if model.vis.global_.offwidth < self._rw or model.vis.global_.offheight < self._rh:
            raise ValueError(
                f"render size {self._rh}x{self._rw} exceeds the model's offscreen framebuffer "
                f"{model.vis.global_.offheight}x{model.vis.global_.offwidth}"
            )
        self._gl.make_current()
        if self._con is not None:
            self._con.free()
        self._con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
        self._scene = mujoco.MjvScene(model, maxgeom=400)
        self._cam.fixedcamid = model.camera(self.camera).id
        self._model = model
        self._geom_index = {}

    def _scene_index(self, geom_id: int) -> int:
        """Index in the visual scene of a model geom (cached; the order is fixed for a model)."""
        i = self._geom_index.get(geom_id, -1)
        geoms = self._scene.geoms
        if 0 <= i < self._scene.ngeom and geoms[i].objid == geom_id and geoms[i].objtype == mujoco.mjtObj.mjOBJ_GEOM:
            return i
        for i in range(self._scene.ngeom):
            if geoms[i].objtype == mujoco.mjtObj.mjOBJ_GEOM and geoms[i].objid == geom_id:
                self._geom_index[geom_id] = i
                return i
        return -1

    def render(self, data: mujoco.MjData, recolour: dict[int, tuple] | None = None) -> np.ndarray:
        """A new (H, W, 3) uint8 image of the current state; `recolour` maps model geom ids to the
        rgba to draw them in this frame (the model is left unchanged)."""
        if self._con is None:
            raise RuntimeError("render called after close()")
        self._gl.make_current()
        mujoco.mjv_updateScene(
            self._model, data, self._opt, self._pert, self._cam, mujoco.mjtCatBit.mjCAT_ALL, self._scene
        )
        if recolour:
            for geom_id, rgba in recolour.items():
                i = self._scene_index(geom_id)
                if i >= 0:
                    self._scene.geoms[i].rgba[:] = rgba
        mujoco.mjr_render(self._rect, self._scene, self._con)
        mujoco.mjr_readPixels(self._buf, None, self._rect, self._con)
        k = self.supersample
        if k == 1:
            return self._buf[::-1].copy()  # OpenGL rows run bottom-up
        blocks = self._buf.reshape(self.height, k, self.width, k, 3).sum(axis=(1, 3), dtype=np.uint16)
        out = ((blocks + (k * k) // 2) // (k * k)).astype(np.uint8)
        return out[::-1].copy()

    def __del__(self):
        try:
            self.close()
        except Exception:  # interpreter shutdown: GL may already be gone
            pass

    def close(self) -> None:
        if getattr(self, "_con", None) is not None:
            self._gl.make_current()
            self._con.free()
            self._con = None
        if getattr(self, "_gl", None) is not None:
            self._gl.free()
            self._gl = None
