"""One offscreen render per step, read back as RGB and linear depth together.

`mujoco.Renderer` renders the scene twice for RGB + depth; reading both buffers from a single `mjr_render`
halves the cost. The GL context is created on first use so every forked/forkserver worker gets its own.
"""

from __future__ import annotations

import atexit
import weakref

import mujoco
import numpy as np

_live_renderers: weakref.WeakSet[RGBDRenderer] = weakref.WeakSet()
_atexit_registered = False


def _close_all() -> None:
    # Runs before MuJoCo's own atexit eglTerminate (registered earlier), so contexts are freed cleanly
    # instead of erroring from GLContext.__del__ during interpreter teardown.
    for renderer in list(_live_renderers):
        renderer.close()


class RGBDRenderer:
    """Renders one fixed camera of a model into (H, W, 3) uint8 RGB and (H, W, 1) float32 depth in metres."""

    def __init__(self, model: mujoco.MjModel, camera_id: int, width: int, height: int, option=None):
        self._model = model
        self._width, self._height = width, height
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        global _atexit_registered
        self._ctx = mujoco.GLContext(width, height)
        self._ctx.make_current()
        if not _atexit_registered:
            atexit.register(_close_all)
            _atexit_registered = True
        _live_renderers.add(self)
        self._con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_50)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
        self._scene = mujoco.MjvScene(model, maxgeom=500)
        self._option = option if option is not None else mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._camera.fixedcamid = camera_id
        self._perturb = mujoco.MjvPerturb()
        self._viewport = mujoco.MjrRect(0, 0, width, height)
        self._rgb = np.empty((height, width, 3), dtype=np.uint8)
        self._depth = np.empty((height, width), dtype=np.float32)
        extent = model.stat.extent
        self._near = float(model.vis.map.znear * extent)
        self._far = float(model.vis.map.zfar * extent)

    def _draw(self, data: mujoco.MjData, segmentation: bool) -> None:
        self._ctx.make_current()
        m, opt, cam = self._model, self._option, self._camera
        mujoco.mjv_updateScene(m, data, opt, self._perturb, cam, mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = segmentation
        self._scene.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = segmentation
        mujoco.mjr_render(self._viewport, self._scene, self._con)
        mujoco.mjr_readPixels(self._rgb, self._depth, self._viewport, self._con)

    def _linear_depth(self) -> np.ndarray:
        # Depth-buffer value -> metres along the optical axis (MuJoCo's projection, as in mujoco.Renderer).
        depth = self._near / (1.0 - self._depth[::-1] * (1.0 - self._near / self._far))
        return depth[..., None].astype(np.float32, copy=False)

    def render(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """Fresh (rgb uint8 HxWx3, depth float32 HxWx1 metres along the camera axis), top image row first."""
        self._draw(data, segmentation=False)
        return self._rgb[::-1].copy(), self._linear_depth()

    def segment(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """(geom id per pixel, -1 = none; depth) -- lets tests locate objects without the projection code."""
        self._draw(data, segmentation=True)
        seg = self._rgb[::-1].astype(np.int64)
        segid = seg[..., 0] + seg[..., 1] * 256 + seg[..., 2] * 65536 - 1
        lut = np.full(self._scene.ngeom + 1, -1, dtype=np.int64)
        for i in range(self._scene.ngeom):
            g = self._scene.geoms[i]
            if g.objtype == mujoco.mjtObj.mjOBJ_GEOM and g.segid >= 0:
                lut[g.segid] = g.objid
        segid = np.where((segid >= 0) & (segid < len(lut)), segid, len(lut) - 1)
        return lut[segid], self._linear_depth()

    def close(self) -> None:
        if self._ctx is not None:
            self._con.free()
            self._ctx.free()
            self._ctx = None
