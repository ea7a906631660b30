"""Pictures of a world: the head camera view with detections, and a top view."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from bt_robot.world.api import Detection

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.patches import Circle


def draw_detections(rgb: np.ndarray, dets: list[Detection]) -> np.ndarray:
    """The RGB image with a box and label per detection (green right, red wrong label)."""
    import cv2

    img = rgb.copy()
    for d in dets:
        x, y, w, h = d.bbox
        ok = d.instance is not None and d.label.rsplit(".", 1)[0] == d.instance.rsplit("_", 1)[0]
        col = (40, 200, 40) if ok else (230, 60, 40)
        cv2.rectangle(img, (x, y), (x + w - 1, y + h - 1), col, 1)
        cv2.putText(img, f"{d.label[:-2] if d.label.endswith('.o') else d.label} {d.confidence:.2f}", (x, max(8, y - 2)),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.3, col, 1, cv2.LINE_AA)
    return img


def top_view(ax, world, dets: list[Detection] | None = None) -> None:
    """Draw walls, furniture, objects, the robot, its camera frustum, path and detections."""
    from matplotlib.patches import Polygon, Rectangle

    from bt_robot.world.camera import box_corners

    spec = world.spec
    for r in spec.rooms:
        x0, y0, x1, y1 = r.rect
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color=r.color, zorder=0))
        ax.text(x0 + 0.1, y0 + 0.1, r.name, fontsize=7, color="0.35", zorder=5)
    for group, ec in ((world.walls, "0.2"), (world.furniture, "0.3"), (world.object_boxes, "k")):
        for b in group:
            c = box_corners(b)[::2, :2]
            poly = c[[0, 1, 3, 2]]
            ax.add_patch(Polygon(poly, closed=True, facecolor=b.color, edgecolor=ec, lw=0.4, zorder=2 if b.kind != "object" else 3))
    for loc in spec.locations:
        ax.text(loc.pose[0], loc.pose[1], loc.name, fontsize=5, ha="center", va="center", zorder=6)
    tr = np.array(world.trajectory)
    if len(tr) > 1:
        ax.plot(tr[:, 0], tr[:, 1], "-", color="tab:blue", lw=0.8, zorder=4)
    p = world.robot_pose()
    ax.add_patch(plt_circle(p.x, p.y, world.model.radius))
    ax.arrow(p.x, p.y, 0.4 * math.cos(p.yaw), 0.4 * math.sin(p.yaw), width=0.03, color="tab:blue", zorder=7)
    cam = world.camera_pose()
    half = world.intrinsics.fovx / 2
    for s in (-1, 1):
        a = cam.yaw + s * half
        ax.plot([cam.position[0], cam.position[0] + 4 * math.cos(a)], [cam.position[1], cam.position[1] + 4 * math.sin(a)],
                "--", color="tab:orange", lw=0.6, zorder=7)
    d = world.place_pose("dock")
    ax.plot([d.x], [d.y], "s", color="tab:green", ms=6, zorder=6)
    for det in dets or []:
        ax.plot([det.position[0]], [det.position[1]], "o", mfc="none", mec="tab:red", ms=7, zorder=8)
        ax.text(det.position[0], det.position[1] + 0.12, det.label[:-2], fontsize=5, color="tab:red", zorder=8)
    xs = [r.rect[0] for r in spec.rooms] + [r.rect[2] for r in spec.rooms]
    ys = [r.rect[1] for r in spec.rooms] + [r.rect[3] for r in spec.rooms]
    ax.set_xlim(min(xs) - 0.3, max(xs) + 0.3)
    ax.set_ylim(min(ys) - 0.3, max(ys) + 0.3)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def plt_circle(x: float, y: float, r: float) -> Circle:
    """A translucent circle patch for the robot's base."""
    from matplotlib.patches import Circle

    return Circle((x, y), r, facecolor="tab:blue", alpha=0.35, edgecolor="tab:blue", zorder=7)


def snapshot(world, dets: list[Detection], out: Path, title: str = "") -> None:
    """Save a picture of the world to ``out``: the head camera with detections, the robot from
    behind (when there is one), and a top view."""
    from bt_robot.plotting import pyplot

    plt = pyplot()

    frame = world.last_frame()
    outside = None
    if hasattr(world, "render_view") and getattr(world, "robot", None) is not None:
        p = world.robot_pose()
        back = 1.6
        outside = world.render_view((p.x - back * math.cos(p.yaw), p.y - back * math.sin(p.yaw), 2.0), p.yaw, 0.45,
                                    width=480, height=360)
    n = 3 if outside is not None else 2
    ratios = [1, 1, 1.3] if outside is not None else [1, 1.3]
    fig, axes = plt.subplots(1, n, figsize=(6.5 * n - 0.5, 5.2), gridspec_kw={"width_ratios": ratios})
    if outside is not None:
        axes[-2].imshow(outside)
        axes[-2].set_title(f"the robot ({world.model.name}) from behind", fontsize=9)
        axes[-2].axis("off")
    if frame is not None:
        axes[0].imshow(draw_detections(frame, dets))
        axes[0].set_title(f"head camera: {len(dets)} detections (green right, red wrong label)", fontsize=9)
    else:
        axes[0].text(0.5, 0.5, "no rendering (physics-only mode)", ha="center", va="center")
        axes[0].set_title(f"{len(dets)} detections", fontsize=9)
    axes[0].axis("off")
    top_view(axes[-1], world, dets)
    axes[-1].set_title(title or f"top view of {world.spec.name!r}", fontsize=9)
    from bt_robot.plotting import save_figure

    save_figure(fig, out, dpi=130)
