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


class SceneRenderer:
    """Renders one fixed camera of a model to uint8 (H, W, 3).

    Args:
        model: the scene model (its offscreen framebuffer must be at least height x width).
        height, width: image size in pixels.
        camera: name of the model camera to render.
    """

    def __init__(self, model: mujoco.MjModel, height: int, width: int, camera: str):
        self.height, self.width, self.camera = int(height), int(width), camera
        self._gl = _gl_context_cls()(self.width, self.height)
        self._gl.make_current()
        self._con: mujoco.MjrContext | None = None
        self._rect = mujoco.MjrRect(0, 0, self.width, self.height)
        self._opt = mujoco.MjvOption()
        self._pert = mujoco.MjvPerturb()
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._buf = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self._model: mujoco.MjModel | None = None
        self.set_model(model)

    def set_model(self, model: mujoco.MjModel) -> None:
        """Switch to another model (a new scene)."""
        if model is self._model:
            return
        if model.vis.global_.offwidth < self.width or model.vis.global_.offheight < self.height:
            raise ValueError(
                f"image size {self.height}x{self.width} exceeds the model's offscreen framebuffer "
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

    def render(self, data: mujoco.MjData) -> np.ndarray:
        """A new (H, W, 3) uint8 image of the current state."""
        if self._con is None:
            raise RuntimeError("render called after close()")
        self._gl.make_current()
        mujoco.mjv_updateScene(
            self._model, data, self._opt, self._pert, self._cam, mujoco.mjtCatBit.mjCAT_ALL, self._scene
        )
        mujoco.mjr_render(self._rect, self._scene, self._con)
        mujoco.mjr_readPixels(self._buf, None, self._rect, self._con)
        return self._buf[::-1].copy()  # OpenGL rows run bottom-up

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
