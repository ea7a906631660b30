"""The robot's camera: its pose in the scene and its image with the detections drawn."""

from __future__ import annotations

import math

import numpy as np

from bt_robot.live import RobotState


def camera_rotation(yaw: float, pitch: float) -> np.ndarray:
    """3x3 world-from-camera rotation in OpenCV convention (+Z forward, +X right, +Y down),
    for a camera heading ``yaw`` (world Z up) and tilted down by ``pitch``."""
    forward = np.array([math.cos(yaw) * math.cos(pitch), math.sin(yaw) * math.cos(pitch), -math.sin(pitch)])
    right = np.array([math.sin(yaw), -math.cos(yaw), 0.0])
    down = np.cross(forward, right)
    return np.stack([right, down, forward], axis=1)


def rotation_to_wxyz(r: np.ndarray) -> tuple[float, float, float, float]:
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method)."""
    tr = float(np.trace(r))
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w, x, y, z = 0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2
        w, x, y, z = (r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s
    elif r[1, 1] > r[2, 2]:
        s = math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2
        w, x, y, z = (r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s
    else:
        s = math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2
        w, x, y, z = (r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s
    return (w, x, y, z)


def yaw_wxyz(yaw: float) -> tuple[float, float, float, float]:
    """The quaternion (w, x, y, z) of a turn by ``yaw`` about +z."""
    return (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))


def camera_pose(robot: RobotState) -> tuple[tuple[float, float, float, float], tuple[float, float, float]]:
    """(wxyz, position) of the robot's camera frustum."""
    wxyz = rotation_to_wxyz(camera_rotation(robot.yaw, robot.camera_pitch))
    return wxyz, (robot.x, robot.y, robot.camera_height)


def as_rgb8(image: np.ndarray) -> np.ndarray:
    """A contiguous H x W x 3 uint8 copy of a grey, RGB or RGBA image (floats in 0..1 scaled)."""
    a = np.asarray(image)
    if a.dtype.kind == "f":
        a = np.clip(a * (255.0 if a.size and float(np.nanmax(a)) <= 1.0 else 1.0), 0, 255)
    a = a.astype(np.uint8, copy=False)
    if a.ndim == 2:
        a = np.repeat(a[:, :, None], 3, axis=2)
    elif a.ndim == 3 and a.shape[2] == 1:
        a = np.repeat(a, 3, axis=2)
    elif a.ndim != 3 or a.shape[2] < 3:
        raise ValueError(f"camera image of shape {a.shape}: expected H x W, H x W x 3 or H x W x 4")
    return np.ascontiguousarray(a[:, :, :3]).copy()


def draw_detections(rgb: np.ndarray, detections: tuple[dict, ...] | list[dict]) -> np.ndarray:
    """A copy of ``rgb`` (H x W x 3 uint8) with each detection's box and label drawn."""
    import cv2

    img = as_rgb8(rgb)
    h, w = img.shape[:2]
    thick = max(1, round(min(h, w) / 240))
    for det in detections:
        try:
            x, y, bw, bh = (int(round(float(v))) for v in det.get("bbox", (0, 0, 0, 0)))
        except (TypeError, ValueError):
            continue
        x0, y0 = max(0, x), max(0, y)
        x1, y1 = min(w - 1, x + bw), min(h - 1, y + bh)
        if x1 <= x0 or y1 <= y0:
            continue
        color = (255, 220, 0)
        cv2.rectangle(img, (x0, y0), (x1, y1), color, thick)
        text = str(det.get("label", "?"))
        if "confidence" in det and det["confidence"] is not None:
            text += f" {float(det['confidence']):.2f}"
        scale = 0.4 * thick
        (tw, th), base = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, scale, 1)
        ty = y0 - 3 if y0 - th - 4 >= 0 else y0 + th + 3
        cv2.rectangle(img, (x0, ty - th - 2), (min(w - 1, x0 + tw + 2), ty + base - 1), color, -1)
        cv2.putText(img, text, (x0 + 1, ty - 1), cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), 1, cv2.LINE_AA)
    return img
