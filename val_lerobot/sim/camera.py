"""Where the scene camera's pixels land: a pinhole model of the compiled camera, for measuring the view.

`CameraView(model)` reads the camera's pose and field of view from a compiled scene, so what it
reports is what the renderer draws: `project` maps world points to pixel coordinates,
`pixel_size` gives the table-plane size of one pixel at a point (cm per pixel along world x and y),
and `coverage` the fraction of the image a 3-D box (the hand workspace) covers.
"""

from __future__ import annotations

import itertools
import math

import mujoco
import numpy as np

from val_lerobot.constants import CAMERA, IMAGE_SIZE


class CameraView:
    """The pinhole projection of `camera` in `model` for a square image of `image_size` pixels."""

    def __init__(self, model: mujoco.MjModel, image_size: int = IMAGE_SIZE, camera: str = CAMERA):
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
        mujoco.mj_camlight(model, data)
        cid = model.camera(camera).id
        self.pos = data.cam_xpos[cid].copy()
        self.rot = data.cam_xmat[cid].reshape(3, 3).copy()  # columns: camera x (right), y (up), z (backwards)
        self.size = int(image_size)
        self.focal = (self.size / 2) / math.tan(math.radians(float(model.cam_fovy[cid])) / 2)

    def project(self, points) -> np.ndarray:
        """(N, 2) pixel coordinates (u to the right, v down, 0..size at the image edges) of (N, 3) world points."""
        d = (np.atleast_2d(np.asarray(points, dtype=np.float64)) - self.pos) @ self.rot
        depth = -d[:, 2]
        return np.stack([self.size / 2 + self.focal * d[:, 0] / depth, self.size / 2 - self.focal * d[:, 1] / depth], -1)

    def pixel_size(self, point) -> tuple[float, float]:
        """Centimetres of table covered by one pixel at `point`, along world x and along world y."""
        p = np.asarray(point, dtype=np.float64)
        step = 1e-3
        uv = self.project([p, p + [step, 0, 0], p + [0, step, 0]])
        return (100 * step / float(np.linalg.norm(uv[1] - uv[0])), 100 * step / float(np.linalg.norm(uv[2] - uv[0])))

    def coverage(self, low, high, samples: int = 120) -> float:
        """Fraction of the image's pixels onto which some point of the box [low, high] (its surface) projects."""
        low, high = np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)
        s = np.linspace(0.0, 1.0, samples)
        a, b = (g.ravel() for g in np.meshgrid(s, s))
        faces = []
        for axis, value in itertools.product(range(3), (0, 1)):
            u, v = (i for i in range(3) if i != axis)
            pts = np.empty((len(a), 3))
            pts[:, axis] = (low, high)[value][axis]
            pts[:, u] = low[u] + a * (high[u] - low[u])
            pts[:, v] = low[v] + b * (high[v] - low[v])
            faces.append(pts)
        uv = np.floor(self.project(np.concatenate(faces))).astype(int)
        uv = uv[((uv >= 0) & (uv < self.size)).all(axis=1)]
        hit = np.zeros((self.size, self.size), dtype=bool)
        hit[uv[:, 1], uv[:, 0]] = True
        return float(hit.mean())
