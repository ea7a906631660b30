"""Detectors: what the robot reports seeing in one camera frame.

A :class:`Detector` turns a :class:`Frame` into :class:`~bt_robot.world.api.Detection` s.
The default, :class:`NoisyDetector`, takes the true visible objects of the frame (from the
segmentation image when rendering, or from frustum + ray casts in physics-only mode: both are
:class:`Blob` s) and applies a seeded noise model standing in for a learned detector: misses,
label confusions between similar classes, box and position jitter, confidence. A learned
detector (YOLO and the like) implements the same ``detect(frame)`` on ``frame.rgb`` and
``frame.points``, and sets ``reads_rgb = True`` (the rendered world fetches the colour image
only for a detector that reads it, or when someone looks at the camera); none is shipped or
downloaded.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from bt_robot.world.api import Detection, NoiseConfig
from bt_robot.world.layout import infer_support
from bt_robot.world.scene import SceneSpec


@dataclass(frozen=True)
class Blob:
    """One truly visible object in a frame (before noise)."""

    instance: str
    cls: str
    bbox: tuple[int, int, int, int]  # x, y, w, h
    pixel_area: int
    position: tuple[float, float, float]  # world frame


@dataclass
class Frame:
    """One camera frame: the images when rendering, or the visible blobs in physics-only mode."""

    width: int
    height: int
    rgb: np.ndarray | None = None  # HxWx3 uint8
    instance_ids: np.ndarray | None = None  # HxW int32: 0 background, k -> spec.objects[k-1]
    points: np.ndarray | None = None  # HxWx3 float32 world coordinates
    blobs: list[Blob] | None = None  # precomputed (physics-only mode)


class Detector(Protocol):
    """Turns a camera frame into detections (the noisy default, or a learned detector).

    A detector that reads ``frame.rgb`` says so with a class attribute ``reads_rgb = True``;
    without it the rendered world leaves ``frame.rgb`` None (it is not fetched)."""

    def detect(self, frame: Frame) -> list[Detection]:
        """The detections in ``frame``."""
        ...


def blobs_from_segmentation(spec: SceneSpec, frame: Frame, min_area: int) -> list[Blob]:
    """Visible objects from the per-object segmentation and position buffers (OpenCV boxes)."""
    import cv2

    ids = frame.instance_ids
    if ids is None:
        return []
    out = []
    present, counts = np.unique(ids[ids > 0], return_counts=True)
    for k, n in zip(present.tolist(), counts.tolist()):
        if n < min_area:
            continue
        mask = (ids == k).astype(np.uint8)
        x, y, w, h = cv2.boundingRect(mask)
        obj = spec.objects[k - 1]
        if frame.points is not None:
            p = frame.points[mask.astype(bool)].mean(axis=0)
            pos = (float(p[0]), float(p[1]), float(p[2]))
        else:
            pos = (math.nan, math.nan, math.nan)
        out.append(Blob(obj.name, obj.cls, (int(x), int(y), int(w), int(h)), int(n), pos))
    return out


SIMILAR = [
    {"mug.o", "cup.o"}, {"apple.o", "tomato.o", "orange.o", "potato.o"},
    {"knife.o", "butterknife.o", "fork.o", "spoon.o"}, {"book.o", "newspaper.o"},
    {"cellphone.o", "remotecontrol.o"}, {"keychain.o", "creditcard.o", "watch.o"},
    {"pillow.o", "towel.o", "cloth.o"}, {"plate.o", "bowl.o"}, {"pot.o", "pan.o", "kettle.o"},
    {"soapbar.o", "dishsponge.o"}, {"spraybottle.o", "soapbottle.o", "glassbottle.o", "winebottle.o"},
    {"pen.o", "pencil.o", "toothbrush.o"}, {"vase.o", "statue.o", "candle.o"},
    {"toiletpaper.o", "papertowelroll.o"}, {"alarmclock.o", "cellphone.o"},
]


def similar_classes(cls: str, scene_classes: list[str]) -> list[str]:
    """Classes a detector may mistake ``cls`` for: its similarity group, else the scene's others."""
    group = sorted(set().union(*[g for g in SIMILAR if cls in g]) - {cls}) if any(cls in g for g in SIMILAR) else []
    return group or sorted(set(scene_classes) - {cls})


class NoisyDetector:
    """Ground-truth blobs plus a seeded noise model (the default detector)."""

    def __init__(self, spec: SceneSpec, noise: NoiseConfig, seed: int = 0) -> None:
        self.spec, self.noise = spec, noise
        self.rng = np.random.default_rng(seed)
        self.scene_classes = sorted({o.cls for o in spec.objects})

    def detect(self, frame: Frame) -> list[Detection]:
        """The frame's visible objects with the seeded noise applied: misses, confusions, jitter, confidence."""
        nz = self.noise
        blobs = frame.blobs if frame.blobs is not None else blobs_from_segmentation(self.spec, frame, nz.min_pixel_area)
        rng = self.rng
        out = []
        for b in blobs:
            if b.pixel_area < nz.min_pixel_area:
                continue
            if rng.random() < nz.miss_rate:
                continue
            label, conf_mean = b.cls, nz.confidence_mean
            if rng.random() < nz.confusion_rate:
                alts = similar_classes(b.cls, self.scene_classes)
                if alts:
                    label = alts[int(rng.integers(len(alts)))]
                    conf_mean = max(0.05, nz.confidence_mean - 0.2)
            conf = float(np.clip(rng.normal(conf_mean, nz.confidence_std), 0.05, 1.0)) if nz.confidence_std > 0 else conf_mean
            x, y, w, h = b.bbox
            if nz.bbox_jitter_px > 0:
                j = rng.normal(0, nz.bbox_jitter_px, 4)
                x0 = int(np.clip(round(x + j[0]), 0, frame.width - 1))
                y0 = int(np.clip(round(y + j[1]), 0, frame.height - 1))
                x1 = int(np.clip(round(x + w + j[2]), x0 + 1, frame.width))
                y1 = int(np.clip(round(y + h + j[3]), y0 + 1, frame.height))
                x, y, w, h = x0, y0, x1 - x0, y1 - y0
            pos = b.position
            if nz.position_jitter_m > 0 and all(math.isfinite(v) for v in pos):
                pj = rng.normal(0, nz.position_jitter_m, 3)
                pos = (pos[0] + float(pj[0]), pos[1] + float(pj[1]), pos[2] + float(pj[2]))
            loc, rel = infer_support(self.spec, b.position)
            room = self.spec.room_at(pos[0], pos[1])
            out.append(Detection(label, b.instance, (x, y, w, h), b.pixel_area, pos, conf, loc, room.name if room else None, rel))
        return out
