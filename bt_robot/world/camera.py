"""A pinhole head camera and the geometric visibility used without rendering.

Camera axes follow SAPIEN: x forward, y left, z up. Visibility casts rays from the camera to
sample points of each object's box and tests them against every other box (walls, furniture
panels, other objects), so occlusion is respected without a renderer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bt_robot.world.detector import Blob
from bt_robot.world.layout import Box


@dataclass(frozen=True)
class CameraPose:
    """Where a camera is and where it looks (SAPIEN axes: x forward, y left, z up)."""

    position: tuple[float, float, float]
    yaw: float  # heading of the optical axis
    pitch: float  # positive looks down

    def axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The forward, left and up unit vectors in the world frame."""
        cy, sy, cp, sp = math.cos(self.yaw), math.sin(self.yaw), math.cos(self.pitch), math.sin(self.pitch)
        f = np.array([cp * cy, cp * sy, -sp])
        left = np.array([-sy, cy, 0.0])
        u = np.array([sp * cy, sp * sy, cp])
        return f, left, u

    def quaternion(self) -> tuple[float, float, float, float]:
        """wxyz quaternion: rotate about z by yaw, then about the new y by pitch."""
        w1, z1 = math.cos(self.yaw / 2), math.sin(self.yaw / 2)
        w2, y2 = math.cos(self.pitch / 2), math.sin(self.pitch / 2)
        return (w1 * w2, -z1 * y2, w1 * y2, w2 * z1)


@dataclass(frozen=True)
class Intrinsics:
    """A pinhole camera's image size and vertical field of view."""

    width: int
    height: int
    fovy: float  # radians

    @property
    def f(self) -> float:
        """The focal length in pixels."""
        return (self.height / 2) / math.tan(self.fovy / 2)

    @property
    def fovx(self) -> float:
        """The horizontal field of view (radians)."""
        return 2 * math.atan((self.width / 2) / self.f)


def project(cam: CameraPose, k: Intrinsics, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pixel coordinates (N x 2) and depth along the optical axis (N) of world points."""
    f, left, u = cam.axes()
    d = pts - np.asarray(cam.position)
    z, xl, xu = d @ f, d @ left, d @ u
    zs = np.where(z > 1e-6, z, 1e-6)
    px = k.width / 2 - k.f * xl / zs
    py = k.height / 2 - k.f * xu / zs
    return np.stack([px, py], axis=1), z


def box_corners(b: Box, shrink: float = 1.0) -> np.ndarray:
    """The eight corners (8 x 3) of a box, its half sizes scaled by ``shrink``."""
    c, s = math.cos(b.yaw), math.sin(b.yaw)
    hx, hy, hz = (v * shrink for v in b.half)
    out = []
    for sx in (-1, 1):
        for sy in (-1, 1):
            for sz in (-1, 1):
                lx, ly = sx * hx, sy * hy
                out.append((b.center[0] + c * lx - s * ly, b.center[1] + s * lx + c * ly, b.center[2] + sz * hz))
    return np.array(out)


class Occluders:
    """All boxes packed in arrays for vectorised ray casts."""

    def __init__(self, boxes: list[Box]) -> None:
        self.names = [b.name for b in boxes]
        self.c = np.array([b.center for b in boxes], float).reshape(-1, 3)
        self.h = np.array([b.half for b in boxes], float).reshape(-1, 3)
        yaw = np.array([b.yaw for b in boxes], float)
        self.cos, self.sin = np.cos(yaw), np.sin(yaw)

    def blocked(self, origin: np.ndarray, targets: np.ndarray, ignore: np.ndarray) -> np.ndarray:
        """For rays origin->targets[i] (N x 3), whether any box not in ignore[i] (N x B bool) lies between."""
        o = origin[None, None, :] - self.c[None, :, :]  # 1 x B x 3
        d = (targets[:, None, :] - origin[None, None, :]).repeat(len(self.c), axis=1)  # N x B x 3
        cos, sin = self.cos[None, :], self.sin[None, :]
        ox = cos * o[..., 0] + sin * o[..., 1]
        oy = -sin * o[..., 0] + cos * o[..., 1]
        oz = o[..., 2]
        dx = cos * d[..., 0] + sin * d[..., 1]
        dy = -sin * d[..., 0] + cos * d[..., 1]
        dz = d[..., 2]
        tmin = np.zeros(dx.shape)
        tmax = np.full(dx.shape, 0.999)
        for oc, dc, hc in ((ox, dx, self.h[None, :, 0]), (oy, dy, self.h[None, :, 1]), (oz, dz, self.h[None, :, 2])):
            with np.errstate(divide="ignore", invalid="ignore"):
                inv = 1.0 / np.where(np.abs(dc) < 1e-12, 1e-12, dc)
            t1, t2 = (-hc - oc) * inv, (hc - oc) * inv
            tmin = np.maximum(tmin, np.minimum(t1, t2))
            tmax = np.minimum(tmax, np.maximum(t1, t2))
        hit = (tmax >= tmin) & ~ignore
        return hit.any(axis=1)


# fraction of the projected box an object covers, calibrated on the renderer (default scene, all places)
FILL = {"box": 0.69, "cylinder": 0.56, "sphere": 0.41}


def visible_blobs(cam: CameraPose, k: Intrinsics, objects: list[Box], classes: dict[str, str],
                  occ: Occluders, max_range: float) -> list[Blob]:
    """Objects in the frustum with at least one unoccluded sample point."""
    cand = []
    f, _, _ = cam.axes()
    cpos = np.asarray(cam.position)
    for b in objects:
        d = np.asarray(b.center) - cpos
        dist = float(np.linalg.norm(d))
        if dist > max_range or dist < 0.05 or float(d @ f) <= 0.1:
            continue
        corners = box_corners(b)
        px, depth = project(cam, k, corners)
        if (depth <= 0.05).any():
            continue
        x0, y0 = px.min(axis=0)
        x1, y1 = px.max(axis=0)
        if x1 < 0 or y1 < 0 or x0 > k.width or y0 > k.height:
            continue
        cand.append((b, corners, (x0, y0, x1, y1)))
    if not cand:
        return []
    name_idx = {n: i for i, n in enumerate(occ.names)}
    samples, owners = [], []
    for ci, (b, _, _) in enumerate(cand):
        pts = box_corners(b, 0.6)
        pts = np.vstack([pts, np.asarray(b.center)[None, :]])
        samples.append(pts)
        owners.extend([ci] * len(pts))
    targets = np.vstack(samples)
    owners_a = np.array(owners)
    ignore = np.zeros((len(targets), len(occ.names)), bool)
    for ci, (b, _, _) in enumerate(cand):
        j = name_idx.get(b.name)
        if j is not None:
            ignore[owners_a == ci, j] = True
    blocked = occ.blocked(cpos, targets, ignore)
    # the sample must also project inside the image
    pix, _ = project(cam, k, targets)
    inside = (pix[:, 0] >= 0) & (pix[:, 0] < k.width) & (pix[:, 1] >= 0) & (pix[:, 1] < k.height)
    seen = ~blocked & inside
    out = []
    for ci, (b, _, (x0, y0, x1, y1)) in enumerate(cand):
        m = owners_a == ci
        frac = float(seen[m].mean())
        if frac <= 0:
            continue
        cx0, cy0 = max(0, int(math.floor(x0))), max(0, int(math.floor(y0)))
        cx1, cy1 = min(k.width, int(math.ceil(x1))), min(k.height, int(math.ceil(y1)))
        w, h = cx1 - cx0, cy1 - cy0
        if w <= 0 or h <= 0:
            continue
        area = int(w * h * frac * FILL.get(b.shape, 0.8))
        out.append(Blob(b.name, classes[b.name], (cx0, cy0, w, h), area, (float(b.center[0]), float(b.center[1]), float(b.center[2]))))
    return out
