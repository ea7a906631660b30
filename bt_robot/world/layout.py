"""Geometry derived from a scene: wall boxes, furniture panels, object rest poses.

Pure Python + numpy. Everything the simulator builds, the planner avoids and the geometric
detector ray-casts against comes from here, so the three agree.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

from bt_robot.world.scene import Location, SceneObject, SceneSpec, instance_prefix
from bt_robot.world.scene_io import door_wall


@dataclass(frozen=True)
class Box:
    """An oriented box: centre, half extents (local x, y, z), yaw about z."""

    name: str  # owner: wall_3, countertop_1, mug_2
    kind: str  # "wall" | "location" | "object"
    center: tuple[float, float, float]
    half: tuple[float, float, float]
    yaw: float
    color: tuple[float, float, float]
    shape: str = "box"  # "box" | "sphere" | "cylinder" (objects)


# -- footprints --------------------------------------------------------------------------
def _rot(yaw: float, x: float, y: float) -> tuple[float, float]:
    c, s = math.cos(yaw), math.sin(yaw)
    return (c * x - s * y, s * x + c * y)


def footprint(loc: Location) -> list[tuple[float, float]]:
    """The four floor corners of a piece of furniture."""
    x, y, yaw = loc.pose
    hx, hy = loc.size[0] / 2, loc.size[1] / 2
    return [(x + dx, y + dy) for dx, dy in (_rot(yaw, sx * hx, sy * hy) for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1)))]


def polygons_overlap(a: list[tuple[float, float]], b: list[tuple[float, float]], eps: float = 1e-4) -> bool:
    """Separating-axis test for two convex polygons."""
    for poly in (a, b):
        n = len(poly)
        for i in range(n):
            x1, y1 = poly[i]
            x2, y2 = poly[(i + 1) % n]
            ax, ay = y1 - y2, x2 - x1
            pa = [ax * px + ay * py for px, py in a]
            pb = [ax * px + ay * py for px, py in b]
            if max(pa) <= min(pb) + eps or max(pb) <= min(pa) + eps:
                return False
    return True


# -- walls -------------------------------------------------------------------------------
def wall_segments(spec: SceneSpec) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """Wall centre lines (start, end) after cutting the doorways."""
    eps = 1e-6
    horiz: dict[float, list[tuple[float, float]]] = {}
    vert: dict[float, list[tuple[float, float]]] = {}
    for r in spec.rooms:
        x0, y0, x1, y1 = r.rect
        horiz.setdefault(round(y0, 6), []).append((x0, x1))
        horiz.setdefault(round(y1, 6), []).append((x0, x1))
        vert.setdefault(round(x0, 6), []).append((y0, y1))
        vert.setdefault(round(x1, 6), []).append((y0, y1))
    gaps_h: dict[float, list[tuple[float, float]]] = {}
    gaps_v: dict[float, list[tuple[float, float]]] = {}
    for d in spec.doors:
        a, b = spec.room(d.rooms[0]).rect, spec.room(d.rooms[1]).rect
        axis, fixed, length, lo = door_wall(a, b)
        c = lo + (length / 2 if d.offset is None else d.offset)
        gap = (c - d.width / 2, c + d.width / 2)
        (gaps_h if axis == "x" else gaps_v).setdefault(round(fixed, 6), []).append(gap)
    segs = []
    for table, gaps, horizontal in ((horiz, gaps_h, True), (vert, gaps_v, False)):
        for fixed, ivs in table.items():
            for lo, hi in _subtract(_union(ivs), gaps.get(fixed, [])):
                if hi - lo > eps:
                    segs.append(((lo, fixed), (hi, fixed)) if horizontal else ((fixed, lo), (fixed, hi)))
    return segs


def _union(ivs: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out: list[list[float]] = []
    for lo, hi in sorted(ivs):
        if out and lo <= out[-1][1] + 1e-6:
            out[-1][1] = max(out[-1][1], hi)
        else:
            out.append([lo, hi])
    return [(a, b) for a, b in out]


def _subtract(ivs: list[tuple[float, float]], gaps: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out = list(ivs)
    for g0, g1 in gaps:
        nxt = []
        for lo, hi in out:
            if g1 <= lo or g0 >= hi:
                nxt.append((lo, hi))
                continue
            if g0 > lo:
                nxt.append((lo, g0))
            if g1 < hi:
                nxt.append((g1, hi))
        out = nxt
    return out


def door_centres(spec: SceneSpec) -> list[tuple[float, float]]:
    """The middle of each door, on its wall (where reachability floods from room to room)."""
    out = []
    for d in spec.doors:
        axis, fixed, length, lo = door_wall(spec.room(d.rooms[0]).rect, spec.room(d.rooms[1]).rect)
        c = lo + (length / 2 if d.offset is None else d.offset)
        out.append((c, fixed) if axis == "x" else (fixed, c))
    return out


WALL_COLOR = (0.92, 0.9, 0.86)


def wall_boxes(spec: SceneSpec) -> list[Box]:
    """One box per wall segment (doorways left open)."""
    t, h = spec.wall_thickness, spec.wall_height
    boxes = []
    for i, ((x0, y0), (x1, y1)) in enumerate(wall_segments(spec)):
        horizontal = abs(y1 - y0) < 1e-9
        length = abs(x1 - x0) if horizontal else abs(y1 - y0)
        hx, hy = ((length + t) / 2, t / 2) if horizontal else (t / 2, (length + t) / 2)
        boxes.append(Box(f"wall_{i}", "wall", ((x0 + x1) / 2, (y0 + y1) / 2, h / 2), (hx, hy, h / 2), 0.0, WALL_COLOR))
    return boxes


# -- furniture ---------------------------------------------------------------------------
PANEL = 0.03


def inner_floor(loc: Location) -> float:
    """Height of the surface that objects "in" the location rest on."""
    sz = loc.size[2]
    if loc.container == "front":
        return round(min(sz * 0.45, 0.9), 3) if sz > 1.0 else round(max(sz * 0.4, PANEL), 3)
    return max(sz - min(0.15, sz * 0.5), PANEL)


def location_boxes(loc: Location) -> list[Box]:
    """Primitive boxes of one piece of furniture in world coordinates."""
    x, y, yaw = loc.pose
    sx, sy, sz = loc.size
    col = loc.color
    parts: list[tuple[tuple[float, float, float], tuple[float, float, float]]] = []  # local centre, half
    if loc.container == "front":  # open at local -y (its front)
        f = inner_floor(loc)
        parts.append(((0, 0, f / 2), (sx / 2, sy / 2, f / 2)))  # plinth up to the inner floor
        parts.append(((0, sy / 2 - PANEL / 2, sz / 2), (sx / 2, PANEL / 2, sz / 2)))  # back
        for s in (-1, 1):
            parts.append(((s * (sx / 2 - PANEL / 2), 0, sz / 2), (PANEL / 2, sy / 2, sz / 2)))  # sides
        parts.append(((0, 0, sz - PANEL / 2), (sx / 2, sy / 2, PANEL / 2)))  # top
    elif loc.container == "basin":  # open at the top
        f = inner_floor(loc)
        parts.append(((0, 0, f / 2), (sx / 2, sy / 2, f / 2)))
        rim = (sz - f) / 2
        zc = f + rim
        for s in (-1, 1):
            parts.append(((0, s * (sy / 2 - PANEL / 2), zc), (sx / 2, PANEL / 2, rim)))
            parts.append(((s * (sx / 2 - PANEL / 2), 0, zc), (PANEL / 2, sy / 2, rim)))
    else:
        parts.append(((0, 0, sz / 2), (sx / 2, sy / 2, sz / 2)))
    out = []
    for i, ((lx, ly, lz), half) in enumerate(parts):
        dx, dy = _rot(yaw, lx, ly)
        shade = 1.0 if i == 0 else 0.9
        out.append(Box(loc.name, "location", (x + dx, y + dy, lz), half, yaw, (col[0] * shade, col[1] * shade, col[2] * shade)))
    return out


def support_height(loc: Location, relation: str) -> float:
    """The height an object rests at on (its top) or in (its inner floor) a location."""
    if relation == "in" and loc.container is not None:
        return inner_floor(loc)
    return loc.size[2]


def support_area(loc: Location, relation: str) -> tuple[float, float]:
    """Usable half extents (local x, y) for objects placed on/in the location."""
    sx, sy = loc.size[0], loc.size[1]
    m = PANEL + 0.02 if relation == "in" else 0.03
    return (max(sx / 2 - m, 0.02), max(sy / 2 - m, 0.02))


# -- objects -----------------------------------------------------------------------------
_SIZES = {  # width, depth, height (metres)
    "mug": (0.09, 0.09, 0.10), "cup": (0.08, 0.08, 0.10), "apple": (0.08, 0.08, 0.08),
    "orange": (0.08, 0.08, 0.08), "tomato": (0.07, 0.07, 0.07), "potato": (0.08, 0.06, 0.06),
    "egg": (0.05, 0.05, 0.06), "bread": (0.25, 0.12, 0.1), "lettuce": (0.15, 0.15, 0.14),
    "knife": (0.25, 0.04, 0.02), "fork": (0.19, 0.03, 0.02), "spoon": (0.18, 0.04, 0.02),
    "butterknife": (0.2, 0.03, 0.02), "spatula": (0.3, 0.07, 0.03), "ladle": (0.3, 0.08, 0.06),
    "plate": (0.24, 0.24, 0.03), "bowl": (0.16, 0.16, 0.07), "pan": (0.3, 0.3, 0.06), "pot": (0.24, 0.24, 0.16),
    "kettle": (0.2, 0.15, 0.22), "bottle": (0.07, 0.07, 0.25), "winebottle": (0.08, 0.08, 0.3),
    "glassbottle": (0.07, 0.07, 0.25), "soapbottle": (0.07, 0.07, 0.18), "book": (0.2, 0.14, 0.04),
    "laptop": (0.34, 0.24, 0.03), "cellphone": (0.08, 0.15, 0.02), "remotecontrol": (0.05, 0.18, 0.03),
    "keychain": (0.08, 0.06, 0.03), "creditcard": (0.09, 0.055, 0.01), "pen": (0.14, 0.02, 0.02),
    "pencil": (0.17, 0.02, 0.02), "pillow": (0.5, 0.35, 0.12), "teddybear": (0.2, 0.15, 0.28),
    "toiletpaper": (0.11, 0.11, 0.11), "towel": (0.3, 0.2, 0.06), "handtowel": (0.25, 0.15, 0.05),
    "soapbar": (0.09, 0.06, 0.03), "spraybottle": (0.09, 0.09, 0.25), "candle": (0.07, 0.07, 0.12),
    "vase": (0.12, 0.12, 0.25), "statue": (0.12, 0.12, 0.25), "alarmclock": (0.12, 0.07, 0.1),
    "watch": (0.05, 0.05, 0.02), "newspaper": (0.3, 0.2, 0.02), "box": (0.3, 0.25, 0.2),
    "basketball": (0.24, 0.24, 0.24), "baseballbat": (0.8, 0.07, 0.07), "tennisracket": (0.65, 0.26, 0.04),
    "cloth": (0.3, 0.3, 0.02), "toothbrush": (0.19, 0.03, 0.03), "saltshaker": (0.05, 0.05, 0.1),
    "peppershaker": (0.05, 0.05, 0.1), "dishsponge": (0.1, 0.07, 0.04), "wateringcan": (0.3, 0.15, 0.25),
    "houseplant": (0.25, 0.25, 0.4), "tissuebox": (0.22, 0.12, 0.1), "glasses": (0.14, 0.05, 0.04),
    "wallet": (0.11, 0.09, 0.02), "charger": (0.07, 0.05, 0.03), "papertowelroll": (0.12, 0.12, 0.26),
}
_SPHERES = {"apple", "orange", "tomato", "basketball", "egg", "potato", "lettuce"}
_CYLINDERS = {"mug", "cup", "bottle", "winebottle", "glassbottle", "soapbottle", "candle", "vase",
              "pot", "bowl", "plate", "toiletpaper", "spraybottle", "saltshaker", "peppershaker",
              "papertowelroll", "kettle", "houseplant", "pan"}
_COLORS = {
    "mug": (0.85, 0.15, 0.15), "apple": (0.8, 0.1, 0.1), "orange": (1.0, 0.55, 0.0), "tomato": (0.9, 0.15, 0.1),
    "lettuce": (0.3, 0.8, 0.3), "bread": (0.8, 0.6, 0.3), "knife": (0.7, 0.7, 0.75), "book": (0.2, 0.3, 0.7),
    "keychain": (0.95, 0.8, 0.1), "toothbrush": (0.1, 0.7, 0.9), "plate": (0.95, 0.95, 0.95),
    "laptop": (0.15, 0.15, 0.15), "pillow": (0.9, 0.9, 0.7), "towel": (0.3, 0.6, 0.9),
}


def _of_class(obj: SceneObject, given, table: dict, from_hash):
    """The scene's own value, else the class's from ``table``, else one derived from a hash of
    the class name (stable across runs, so an unknown class always looks the same)."""
    if given is not None:
        return given
    k = instance_prefix(obj.cls)
    return table[k] if k in table else from_hash(zlib.crc32(k.encode()))


def object_size(obj: SceneObject) -> tuple[float, float, float]:
    """An object's size: its own, its class's, or one derived from its class name."""
    return _of_class(obj, obj.size, _SIZES,
                     lambda h: (0.08 + (h % 7) * 0.02, 0.08 + (h // 7 % 5) * 0.02, 0.06 + (h // 35 % 6) * 0.03))


def object_shape(obj: SceneObject) -> str:
    """How an object is drawn: "sphere", "cylinder" or "box"."""
    k = instance_prefix(obj.cls)
    return "sphere" if k in _SPHERES else "cylinder" if k in _CYLINDERS else "box"


def object_color(obj: SceneObject) -> tuple[float, float, float]:
    """An object's colour: its own, its class's, or one derived from its class name."""
    return _of_class(obj, obj.color, _COLORS,
                     lambda h: (0.2 + (h % 11) / 14, 0.2 + (h // 11 % 11) / 14, 0.2 + (h // 121 % 11) / 14))


# Where objects not yet in the home wait: a row on the ground a kilometre outside the apartment,
# far beyond what a camera in it resolves or a detector's range reaches.
STORAGE = (1000.0, 1000.0, 0.0)


def object_boxes(spec: SceneSpec, present: set[str] | None = None) -> list[Box]:
    """Where each object rests: one box per object (its bounding box), in scene order. An object
    not in ``present`` (None: all are) rests in :data:`STORAGE`; its place in the home stays
    reserved, so an arrival moves no other object."""
    groups: dict[tuple[str, str], list[SceneObject]] = {}
    for o in spec.objects:
        groups.setdefault((o.location, o.relation), []).append(o)
    out: dict[str, Box] = {}
    for (lname, rel), objs in groups.items():
        loc = spec.location(lname)
        ax, ay = support_area(loc, rel)
        z0 = support_height(loc, rel)
        n = len(objs)
        cols = max(1, min(n, math.ceil(math.sqrt(n * ax / max(ay, 1e-3)))))
        rows = math.ceil(n / cols)
        for i, o in enumerate(objs):
            sx, sy, sz = object_size(o)
            if o.offset is not None:
                lx, ly = o.offset
            else:
                c, r = i % cols, i // cols
                lx = -ax + (2 * ax) * (c + 0.5) / cols
                ly = -ay + (2 * ay) * (r + 0.5) / rows
                if rel == "in" and loc.container == "front":
                    ly = min(ly, 0.0) if rows == 1 else ly  # towards the open front
            lx = max(-ax + sx / 2, min(ax - sx / 2, lx)) if ax > sx / 2 else 0.0
            ly = max(-ay + sy / 2, min(ay - sy / 2, ly)) if ay > sy / 2 else 0.0
            dx, dy = _rot(loc.pose[2], lx, ly)
            out[o.name] = Box(o.name, "object", (loc.pose[0] + dx, loc.pose[1] + dy, z0 + sz / 2 + 0.001),
                              (sx / 2, sy / 2, sz / 2), loc.pose[2], object_color(o), object_shape(o))
    boxes = [out[o.name] for o in spec.objects]
    if present is not None:
        for i, (o, b) in enumerate(zip(spec.objects, boxes)):
            if o.name not in present:
                boxes[i] = Box(b.name, b.kind, (STORAGE[0] + 1.0 * i, STORAGE[1], STORAGE[2] + b.half[2] + 0.001),
                               b.half, 0.0, b.color, b.shape)
    return boxes


def infer_support(spec: SceneSpec, p: tuple[float, float, float]) -> tuple[str | None, str | None]:
    """(location, relation) of a point from geometry: the furniture whose footprint holds it."""
    best: tuple[float, str, str] | None = None
    for loc in spec.locations:
        x, y, yaw = loc.pose
        lx, ly = _rot(-yaw, p[0] - x, p[1] - y)
        if abs(lx) > loc.size[0] / 2 + 0.02 or abs(ly) > loc.size[1] / 2 + 0.02:
            continue
        top = loc.size[2]
        if loc.container is not None and p[2] < top - 0.01:
            rel, base = "in", inner_floor(loc)
        else:
            rel, base = "on", top
        gap = abs(p[2] - base)
        if p[2] >= base - 0.03 and (best is None or gap < best[0]):
            best = (gap, loc.name, rel)
    return (best[1], best[2]) if best else (None, None)
