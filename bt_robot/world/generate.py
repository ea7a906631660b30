"""Sample a consistent apartment from the household graph (THOR_U), seeded.

Rooms: the four THOR_U room classes on a 2x2 plan with sampled sizes, three doors.
Furniture: location classes that THOR_U puts in each room (LocInRoom), placed along walls,
clear of doorways and of each other, each reachable by the robot. Objects: (object, location)
pairs THOR_U knows (ObjOnLoc / ObjInLoc, kept only if ObjInRoom allows the room when it says
anything), plus a few classes THOR_U does not know at all, so the robot meets novelties.
"""

from __future__ import annotations

import math
import random
from collections import defaultdict

from bt_robot.errors import UserError
from bt_robot.paths import THOR_U_DIR
from bt_robot.tsv import read_tsv
from bt_robot.world.layout import footprint, polygons_overlap
from bt_robot.world.scene import (
    ROOM_CLASSES,
    Dock,
    Door,
    Location,
    Room,
    SceneObject,
    SceneSpec,
    container_kind,
    instance_prefix,
)

# width, depth, height of a location class (metres)
LOC_SIZES = {
    "countertop.l": (1.6, 0.6, 0.9), "sink.l": (0.8, 0.6, 0.9), "sinkbasin.l": (0.7, 0.5, 0.85),
    "fridge.l": (0.7, 0.7, 1.8), "diningtable.l": (1.2, 0.8, 0.75), "cabinet.l": (0.8, 0.5, 0.9),
    "drawer.l": (0.6, 0.5, 0.8), "microwave.l": (0.5, 0.4, 0.35), "stoveburner.l": (0.6, 0.6, 0.9),
    "coffeemachine.l": (0.35, 0.35, 0.4), "toaster.l": (0.3, 0.2, 0.25), "garbagecan.l": (0.35, 0.35, 0.5),
    "shelf.l": (1.0, 0.4, 1.1), "sidetable.l": (0.5, 0.5, 0.55), "safe.l": (0.5, 0.5, 0.5),
    "sofa.l": (2.0, 0.8, 0.45), "armchair.l": (0.8, 0.8, 0.45), "coffeetable.l": (1.0, 0.6, 0.45),
    "tvstand.l": (1.4, 0.4, 0.5), "desk.l": (1.2, 0.6, 0.75), "chair.l": (0.5, 0.5, 0.45),
    "ottoman.l": (0.6, 0.6, 0.4), "dresser.l": (1.0, 0.5, 0.9), "bed.l": (1.6, 2.0, 0.5),
    "laundryhamper.l": (0.45, 0.45, 0.6), "bathtub.l": (1.6, 0.8, 0.55), "bathtubbasin.l": (1.5, 0.7, 0.5),
    "toilet.l": (0.45, 0.6, 0.45), "cart.l": (0.6, 0.4, 0.8),
}
# Locations too small to stand alone as furniture in this simplified world.
SKIP_LOCS = {"cup.l", "mug.l", "bowl.l", "plate.l", "pan.l", "pot.l", "box.l", "towelholder.l",
             "toiletpaperhanger.l", "handtowelholder.l"}
# Fixtures and furniture-like objects that are not things lying on furniture.
SKIP_OBJS = {"faucet.o", "lightswitch.o", "window.o", "blinds.o", "curtains.o", "showerhead.o",
             "showerdoor.o", "showerglass.o", "showercurtain.o", "stoveknob.o", "mirror.o", "painting.o",
             "poster.o", "television.o", "floorlamp.o", "desklamp.o", "laundryhamperlid.o", "tabletop.o"}
# Household classes THOR_U lacks, with where they plausibly are.
UNKNOWN = {
    "toothbrush.o": ["sinkbasin.l", "countertop.l", "shelf.l"],
    "charger.o": ["desk.l", "sidetable.l", "tvstand.l"],
    "glasses.o": ["sidetable.l", "desk.l", "dresser.l", "coffeetable.l"],
    "headphones.o": ["desk.l", "sofa.l", "bed.l"],
    "wallet.o": ["dresser.l", "sidetable.l", "desk.l"],
    "scissors.o": ["desk.l", "drawer.l", "countertop.l"],
}


def generate_scene(seed: int, n_objects: int = 30, n_unknown: int = 2, furniture_per_room: tuple[int, int] = (3, 5),
                   name: str | None = None, robot_radius: float = 0.33) -> SceneSpec:
    """A sampled apartment; the same seed gives the same apartment."""
    rng = random.Random(seed)
    triples = [t for _, t in read_tsv(THOR_U_DIR / "all.tsv")]
    loc_in_room: dict[str, list[str]] = defaultdict(list)
    obj_room: dict[str, set[str]] = defaultdict(set)
    holds: dict[str, list[tuple[str, str]]] = defaultdict(list)  # location class -> (object, relation)
    for h, r, t in triples:
        if r == "LocInRoom":
            loc_in_room[t].append(h)
        elif r == "ObjInRoom":
            obj_room[h].add(t)
        elif r == "ObjOnLoc":
            holds[t].append((h, "on"))
        elif r == "ObjInLoc":
            holds[t].append((h, "in"))

    rooms = _plan(rng)
    by_cls = {r.cls: r for r in rooms}
    doors = [Door((by_cls[a].name, by_cls[b].name), None, 1.0) for a, b in _door_pairs(rooms)]
    dummy_dock = Dock((0.0, 0.0, 0.0), rooms[0].name)
    locations: list[Location] = []
    counters: dict[str, int] = defaultdict(int)
    for room in rooms:
        cands = sorted({c for c in loc_in_room[room.cls] if c not in SKIP_LOCS and c in LOC_SIZES})
        # prefer locations that hold many objects
        weights = [1 + len(holds[c]) for c in cands]
        k = rng.randint(*furniture_per_room)
        chosen: list[str] = []
        while len(chosen) < k and len(chosen) < len(cands):
            c = rng.choices(cands, weights)[0]
            if c not in chosen:
                chosen.append(c)
        for cls in chosen:
            loc = _place_location(rng, cls, room, rooms, doors, locations, counters)
            if loc is not None:
                locations.append(loc)
    # dock: near a corner of the living room
    spec = SceneSpec(name or f"generated_{seed}", rooms, doors, locations, [], dummy_dock, seed=seed)
    from bt_robot.world.nav import NavGrid

    lr = by_cls["living_room.r"]
    grid = NavGrid(spec, robot_radius, make_places=False)
    dp = grid.nearest_free(lr.rect[0] + 1.0, lr.rect[1] + 1.0, max_dist=3.0) or lr.center
    dock = Dock((round(dp[0], 3), round(dp[1], 3), 0.0), lr.name)
    # keep only furniture whose front the robot can reach from the dock
    reachable = []
    for loc in locations:
        try:
            p = grid.front_of(loc)
        except UserError:  # the robot cannot stand near it: drop it
            continue
        if grid.plan(dp, (p.x, p.y)) is not None:
            reachable.append(loc)
    locations = reachable

    objects: list[SceneObject] = []
    per_loc: dict[str, int] = defaultdict(int)
    pairs = []
    for loc in locations:
        room_cls = next(r.cls for r in rooms if r.name == loc.room)
        for obj, rel in holds[loc.cls]:
            if rel == "in" and container_kind(loc.cls) is None:
                rel = "on"
            if obj in SKIP_OBJS or obj.rsplit(".", 1)[0] + ".l" in LOC_SIZES:
                continue
            if obj_room.get(obj) and room_cls not in obj_room[obj]:
                continue
            if obj.endswith(".o") and instance_prefix(obj) + ".l" == loc.cls:
                continue
            pairs.append((obj, loc, rel))
    rng.shuffle(pairs)
    obj_counts: dict[str, int] = defaultdict(int)
    used: dict[tuple[str, str], list[SceneObject]] = defaultdict(list)
    for obj, loc, rel in pairs:
        if len(objects) >= n_objects:
            break
        if per_loc[loc.name] >= 5 or obj_counts[obj] >= 3:
            continue
        new = _new_object(obj, loc, rel, counters, commit=False)
        if not _fits(loc, rel, used[(loc.name, rel)] + [new]):
            continue
        new = _new_object(obj, loc, rel, counters)
        objects.append(new)
        used[(loc.name, rel)].append(new)
        per_loc[loc.name] += 1
        obj_counts[obj] += 1
    unknown = rng.sample(sorted(UNKNOWN), min(n_unknown, len(UNKNOWN)))
    for cls in unknown:
        preferred = [loc for loc in locations if loc.cls in UNKNOWN[cls]]
        rest = [loc for loc in locations if loc not in preferred]
        rng.shuffle(preferred)
        rng.shuffle(rest)
        for loc in preferred + rest:
            new = _new_object(cls, loc, "on", counters, commit=False)
            if _fits(loc, "on", used[(loc.name, "on")] + [new]):
                new = _new_object(cls, loc, "on", counters)
                objects.append(new)
                used[(loc.name, "on")].append(new)
                break
    return SceneSpec(spec.name, rooms, doors, locations, objects, dock, seed=seed)


def _new_object(cls: str, loc: Location, rel: str, counters: dict[str, int], commit: bool = True) -> SceneObject:
    p = instance_prefix(cls)
    if commit:
        counters[p] += 1
    return SceneObject(f"{p}_{counters[p] + (0 if commit else 1)}", cls, loc.name, rel)


def _fits(loc: Location, rel: str, objs: list[SceneObject]) -> bool:
    """Whether the objects fit side by side in the support's placement grid, and under a container's top."""
    from bt_robot.world.layout import inner_floor, object_size, support_area

    ax, ay = support_area(loc, rel)
    n = len(objs)
    cols = max(1, min(n, math.ceil(math.sqrt(n * ax / max(ay, 1e-3)))))
    rows = math.ceil(n / cols)
    cw, ch = 2 * ax / cols, 2 * ay / rows
    for o in objs:
        sx, sy, sz = object_size(o)
        if sx > cw + 1e-9 or sy > ch + 1e-9:
            return False
        if rel == "in" and loc.container == "front" and inner_floor(loc) + sz > loc.size[2] - 0.04:
            return False
    return True


def _plan(rng: random.Random) -> list[Room]:
    """A 2x2 plan: bottom row slots 0 | 1, top row 2 | 3; room classes shuffled over slots."""
    a = round(rng.uniform(4.0, 5.5), 1)  # bottom split
    b = round(rng.uniform(3.5, 4.5), 1)  # top split
    w = round(max(a, b) + rng.uniform(4.5, 5.5), 1)
    h1 = round(rng.uniform(3.8, 4.5), 1)
    h = round(h1 + rng.uniform(3.8, 4.5), 1)
    rects = [(0.0, 0.0, a, h1), (a, 0.0, w, h1), (0.0, h1, b, h), (b, h1, w, h)]
    classes = list(ROOM_CLASSES)
    rng.shuffle(classes)
    colors = {"kitchen.r": (0.85, 0.82, 0.76), "living_room.r": (0.79, 0.72, 0.61),
              "bedroom.r": (0.73, 0.77, 0.84), "bathroom.r": (0.9, 0.93, 0.94)}
    return [Room(f"{instance_prefix(c)}_1", c, rects[i], colors[c]) for i, c in enumerate(classes)]


def _door_pairs(rooms: list[Room]) -> list[tuple[str, str]]:
    c = [r.cls for r in rooms]
    return [(c[0], c[1]), (c[1], c[3]), (c[0], c[2])]


def _door_zones(room: Room, rooms: list[Room], doors: list[Door]) -> list[list[tuple[float, float]]]:
    from bt_robot.world.scene_io import door_wall

    by = {r.name: r for r in rooms}
    zones = []
    for d in doors:
        if room.name not in d.rooms:
            continue
        axis, fixed, length, lo = door_wall(by[d.rooms[0]].rect, by[d.rooms[1]].rect)
        c = lo + (length / 2 if d.offset is None else d.offset)
        half = d.width / 2 + 0.5
        if axis == "x":
            zones.append([(c - half, fixed - 1.2), (c + half, fixed - 1.2), (c + half, fixed + 1.2), (c - half, fixed + 1.2)])
        else:
            zones.append([(fixed - 1.2, c - half), (fixed + 1.2, c - half), (fixed + 1.2, c + half), (fixed - 1.2, c + half)])
    return zones


def _place_location(rng: random.Random, cls: str, room: Room, rooms: list[Room], doors: list[Door],
                    placed: list[Location], counters: dict[str, int]) -> Location | None:
    sx, sy, sz = LOC_SIZES[cls]
    x0, y0, x1, y1 = room.rect
    m = 0.06  # off the wall's inner face (walls are 0.1 thick)
    zones = _door_zones(room, rooms, doors)
    for _ in range(60):
        side = rng.randrange(4)  # 0 north, 1 south, 2 west, 3 east: back against that wall
        yaw = {0: 0.0, 1: math.pi, 2: math.pi / 2, 3: -math.pi / 2}[side]
        if side in (0, 1):
            lo, hi = x0 + m + sx / 2, x1 - m - sx / 2
            if hi <= lo:
                continue
            x = round(rng.uniform(lo, hi), 2)
            y = y1 - m - sy / 2 if side == 0 else y0 + m + sy / 2
        else:
            lo, hi = y0 + m + sx / 2, y1 - m - sx / 2
            if hi <= lo:
                continue
            y = round(rng.uniform(lo, hi), 2)
            x = x0 + m + sy / 2 if side == 2 else x1 - m - sy / 2
        counters_key = instance_prefix(cls)
        cand = Location(f"{counters_key}_{counters[counters_key] + 1}", cls, room.name, (round(x, 3), round(y, 3), yaw),
                        (sx, sy, sz), _loc_color(cls))
        fp = footprint(cand)
        # keep a corridor: grow the footprint by the space the robot needs in front
        if any(polygons_overlap(fp, z) for z in zones):
            continue
        grown = _grown(cand, 0.15)
        if any(polygons_overlap(grown, _grown(p, 0.15)) for p in placed if p.room == room.name):
            continue
        front = _front_zone(cand, 0.9)
        if any(polygons_overlap(front, footprint(p)) or polygons_overlap(_front_zone(p, 0.9), fp)
               for p in placed if p.room == room.name):
            continue
        counters[counters_key] += 1
        return cand
    return None


def _grown(loc: Location, g: float) -> list[tuple[float, float]]:
    return footprint(Location(loc.name, loc.cls, loc.room, loc.pose, (loc.size[0] + 2 * g, loc.size[1] + 2 * g, loc.size[2])))


def _front_zone(loc: Location, depth: float) -> list[tuple[float, float]]:
    x, y, yaw = loc.pose
    off = loc.size[1] / 2 + depth / 2
    cx, cy = x + math.sin(yaw) * off, y - math.cos(yaw) * off
    return footprint(Location(loc.name, loc.cls, loc.room, (cx, cy, yaw), (loc.size[0], depth, 0.1)))


def _loc_color(cls: str) -> tuple[float, float, float]:
    from bt_robot.world.scene_io import default_location_color

    return default_location_color(cls)
