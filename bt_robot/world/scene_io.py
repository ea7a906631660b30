"""Reading, validating and writing scene files (YAML).

Errors name the file, the line and the key path, e.g.
``scenes/x.yaml:41: objects[3].on: 'cuonter' is not a location in this scene; did you mean 'counter'?``
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import yaml

from bt_robot.world.scene import (
    RELATIONS,
    ROOM_CLASSES,
    Dock,
    Door,
    Location,
    Room,
    SceneError,
    SceneObject,
    SceneSpec,
    container_kind,
    did_you_mean,
)

_NAMED_COLORS = {
    "white": (0.95, 0.95, 0.95), "black": (0.08, 0.08, 0.08), "grey": (0.5, 0.5, 0.5),
    "gray": (0.5, 0.5, 0.5), "red": (0.85, 0.15, 0.12), "green": (0.2, 0.7, 0.25),
    "blue": (0.15, 0.3, 0.85), "yellow": (0.95, 0.85, 0.2), "orange": (0.95, 0.55, 0.1),
    "brown": (0.5, 0.32, 0.18), "wood": (0.6, 0.45, 0.3), "beige": (0.85, 0.8, 0.65),
    "pink": (0.95, 0.6, 0.7), "purple": (0.55, 0.25, 0.7), "cyan": (0.2, 0.8, 0.85),
    "silver": (0.75, 0.75, 0.78),
}


# Bounds on what a scene may hold: a home, not a city (each is far above the shipped scenes and
# keeps a run's navigation grid, physics and memory small).
MAX_SCENE_BYTES = 2_000_000
MAX_VALUES = 200_000  # YAML values after aliases are expanded (a "billion laughs" file has 10^9)
MAX_ROOMS = 40
MAX_LOCATIONS = 400
MAX_OBJECTS = 1000
MAX_EXTENT = 50.0  # metres: every coordinate within +-MAX_EXTENT (so a room side is at most 100 m)
MAX_SIZE = 10.0  # metres: the largest piece of furniture or object, and a door's width


def _compose(text: str) -> yaml.Node | None:
    """The YAML node tree of ``text``: with libyaml's parser when PyYAML has it (the same nodes,
    tags and lines, about ten times faster), else PyYAML's own. A text libyaml refuses is parsed
    again by PyYAML's, so an error reads the same either way."""
    fast = getattr(yaml, "CSafeLoader", None)
    if fast is not None:
        try:
            return yaml.compose(text, Loader=fast)
        except yaml.YAMLError:
            pass
    return yaml.compose(text, Loader=yaml.SafeLoader)


class _Doc:
    """Plain data of a YAML file plus the line of every key path."""

    def __init__(self, path: Path, text: str) -> None:
        self.path = path
        self.lines: dict[str, int] = {}
        self._budget = MAX_VALUES
        if len(text) > MAX_SCENE_BYTES:
            raise SceneError(path, None, f"{len(text):,} characters; a scene file may have at most {MAX_SCENE_BYTES:,}")
        try:
            node = _compose(text)
        except RecursionError:
            raise SceneError(path, None, "nests mappings or lists too deeply to read; write it flatter") from None
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            line = mark.line + 1 if mark is not None else None
            raise SceneError(path, line, f"not valid YAML: {getattr(exc, 'problem', exc)}") from None
        try:
            self.data = self._walk(node, "") if node is not None else {}
        except RecursionError:
            raise SceneError(path, None, "nests mappings or lists too deeply to read; write it flatter") from None

    def _walk(self, node: yaml.Node, key: str) -> Any:
        self._budget -= 1
        if self._budget < 0:
            raise SceneError(self.path, node.start_mark.line + 1,
                             f"more than {MAX_VALUES:,} values once its aliases (*name) are expanded: not a scene "
                             "(a YAML alias bomb?)")
        self.lines[key] = node.start_mark.line + 1
        if isinstance(node, yaml.MappingNode):
            out = {}
            for k, v in node.value:
                name = str(k.value)
                sub = f"{key}.{name}" if key else name
                if name in out:
                    raise SceneError(self.path, k.start_mark.line + 1, f"{sub}: duplicate key (also on line {self.lines[sub]})")
                self.lines[sub] = k.start_mark.line + 1
                out[name] = self._walk(v, sub)
                self.lines[sub] = k.start_mark.line + 1
            return out
        if isinstance(node, yaml.SequenceNode):
            return [self._walk(v, f"{key}[{i}]") for i, v in enumerate(node.value)]
        try:
            return yaml.SafeLoader("").construct_object(node)  # scalar
        except (yaml.YAMLError, ValueError, TypeError, OverflowError) as exc:  # e.g. a '=' or a date 2026-13-45
            msg = getattr(exc, "problem", None) or str(exc).splitlines()[0]
            raise SceneError(self.path, node.start_mark.line + 1,
                             f"{key or 'value'}: {node.value!r} cannot be read ({msg})") from None

    def err(self, key: str, msg: str) -> SceneError:
        k = key
        while k and k not in self.lines:
            k = k.rsplit(".", 1)[0] if "." in k else ""
        return SceneError(self.path, self.lines.get(k), f"{key}: {msg}" if key else msg)


def _num(doc: _Doc, key: str, v: Any, *, positive: bool = False, most: float = MAX_EXTENT) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise doc.err(key, f"expected a number, got {v!r}")
    if not math.isfinite(v):
        raise doc.err(key, f"expected a finite number, got {v!r}")
    if positive and v <= 0:
        raise doc.err(key, f"must be positive, got {v!r}")
    if abs(v) > most:
        raise doc.err(key, f"{v!r} is out of bounds: at most {most:g} {'degrees' if most == 720 else 'm'} "
                           "(a scene is one home)")
    return float(v)


def _vec(doc: _Doc, key: str, v: Any, n: int, *, positive: bool = False, most: float = MAX_EXTENT) -> tuple[float, ...]:
    if not isinstance(v, list) or len(v) != n:
        raise doc.err(key, f"expected a list of {n} numbers, got {v!r}")
    return tuple(_num(doc, f"{key}[{i}]", x, positive=positive, most=most) for i, x in enumerate(v))


def _vec2(doc: _Doc, key: str, v: Any, *, most: float = MAX_EXTENT) -> tuple[float, float]:
    x, y = _vec(doc, key, v, 2, most=most)
    return (x, y)


def _vec3(doc: _Doc, key: str, v: Any, *, positive: bool = False, most: float = MAX_EXTENT) -> tuple[float, float, float]:
    x, y, z = _vec(doc, key, v, 3, positive=positive, most=most)
    return (x, y, z)


def _vec4(doc: _Doc, key: str, v: Any) -> tuple[float, float, float, float]:
    a, b, c, d = _vec(doc, key, v, 4)
    return (a, b, c, d)


def _pose(doc: _Doc, key: str, v: Any) -> tuple[float, float, float]:
    """[x, y, yaw in degrees]: x and y within the home's bounds, yaw within +-720 degrees."""
    if not isinstance(v, list) or len(v) != 3:
        raise doc.err(key, f"expected a list of 3 numbers, got {v!r}")
    return (_num(doc, f"{key}[0]", v[0]), _num(doc, f"{key}[1]", v[1]), _num(doc, f"{key}[2]", v[2], most=720))


def _color(doc: _Doc, key: str, v: Any) -> tuple[float, float, float]:
    if isinstance(v, str):
        s = v.strip().lower()
        if s in _NAMED_COLORS:
            return _NAMED_COLORS[s]
        if s.startswith("#") and len(s) == 7:
            try:
                return (int(s[1:3], 16) / 255, int(s[3:5], 16) / 255, int(s[5:7], 16) / 255)
            except ValueError:
                pass
        raise doc.err(key, f"{v!r} is not a colour: use '#rrggbb', [r, g, b] in 0..1, or one of "
                           f"{', '.join(sorted(_NAMED_COLORS))}")
    c = _vec3(doc, key, v)
    if not all(0 <= x <= 1 for x in c):
        raise doc.err(key, f"colour components must be in 0..1, got {v!r}")
    return c


def _str(doc: _Doc, key: str, v: Any) -> str:
    if not isinstance(v, str) or not v.strip():
        raise doc.err(key, f"expected a name, got {v!r}")
    return v.strip()


def _cls(doc: _Doc, key: str, v: Any, kind: str) -> str:
    s = _str(doc, key, v)
    if "." not in s:
        s = f"{s}.{kind}"
    elif not s.endswith(f".{kind}"):
        raise doc.err(key, f"{s!r} should end in '.{kind}' (the kind suffix of a "
                           f"{ {'r': 'room', 'l': 'location', 'o': 'object'}[kind]} class)")
    return s


def _check_keys(doc: _Doc, key: str, d: Any, allowed: set[str], required: set[str]) -> dict:
    if not isinstance(d, dict):
        raise doc.err(key, f"expected a mapping with keys {', '.join(sorted(required))}, got {d!r}")
    for k in d:
        if k not in allowed:
            raise doc.err(f"{key}.{k}", f"unknown key{did_you_mean(k, sorted(allowed))} "
                                        f"(allowed: {', '.join(sorted(allowed))})")
    for k in sorted(required):
        if k not in d:
            raise doc.err(key, f"missing key {k!r}")
    return d


_MOST = {"rooms": MAX_ROOMS, "locations": MAX_LOCATIONS, "objects": MAX_OBJECTS, "doors": 4 * MAX_ROOMS}


def _list(doc: _Doc, key: str, d: dict, *, required: bool = True) -> list:
    v = d.get(key)
    if v is None:
        if required:
            raise doc.err(key, "missing (a list is needed)")
        return []
    if not isinstance(v, list):
        raise doc.err(key, f"expected a list, got {type(v).__name__}")
    if key in _MOST and len(v) > _MOST[key]:
        raise doc.err(key, f"{len(v):,} {key}; a scene may have at most {_MOST[key]:,}")
    return v


def parse_scene(text: str, path: str | Path = "<scene>") -> SceneSpec:
    """The scene in the YAML ``text``, validated; SceneError naming ``path``, line and key."""
    doc = _Doc(Path(path), text)
    top = _check_keys(doc, "", doc.data, {"name", "rooms", "doors", "locations", "objects", "dock",
                                          "wall_height", "wall_thickness", "seed"},
                      {"rooms", "locations", "objects", "dock"})
    name = str(top.get("name", Path(path).stem))
    wall_h = _num(doc, "wall_height", top.get("wall_height", 2.4), positive=True, most=MAX_SIZE)
    wall_t = _num(doc, "wall_thickness", top.get("wall_thickness", 0.1), positive=True, most=1.0)

    names: dict[str, str] = {}

    def unique(key: str, n: str) -> str:
        from bt_robot.errors import UserError
        from bt_robot.kb.terms import check_name

        try:
            check_name(n, "name")  # the run makes an IRI of it: what the KB refuses, the scene refuses
        except UserError as exc:
            raise doc.err(key, str(exc)) from None
        if n == "dock":
            raise doc.err(key, "'dock' is the name of the docking station's place; choose another name")
        if n in names:
            raise doc.err(key, f"name {n!r} is already used by {names[n]}")
        names[n] = key
        return n

    rooms: list[Room] = []
    for i, r in enumerate(_list(doc, "rooms", top)):
        k = f"rooms[{i}]"
        _check_keys(doc, k, r, {"name", "class", "rect", "color"}, {"name", "class", "rect"})
        cls = _cls(doc, f"{k}.class", r["class"], "r")
        if cls not in ROOM_CLASSES:
            raise doc.err(f"{k}.class", f"{cls!r} is not a room class{did_you_mean(cls, list(ROOM_CLASSES))} "
                                        f"(rooms: {', '.join(ROOM_CLASSES)})")
        rect = _vec4(doc, f"{k}.rect", r["rect"])
        if rect[2] - rect[0] < 1.5 or rect[3] - rect[1] < 1.5:
            raise doc.err(f"{k}.rect", f"[x0, y0, x1, y1] must have x1-x0 and y1-y0 at least 1.5 m, got {list(rect)}")
        color = _color(doc, f"{k}.color", r["color"]) if "color" in r else (0.85, 0.85, 0.8)
        rooms.append(Room(unique(f"{k}.name", _str(doc, f"{k}.name", r["name"])), cls, rect, color))
    if not rooms:
        raise doc.err("rooms", "a scene needs at least one room")
    for i, a in enumerate(rooms):
        for j in range(i):
            b = rooms[j]
            if _overlap(a.rect, b.rect):
                raise doc.err(f"rooms[{i}].rect", f"room {a.name!r} overlaps room {b.name!r}")
    room_names = [r.name for r in rooms]
    by_room = {r.name: r for r in rooms}

    doors: list[Door] = []
    for i, d in enumerate(_list(doc, "doors", top, required=len(rooms) > 1)):
        k = f"doors[{i}]"
        _check_keys(doc, k, d, {"between", "offset", "width"}, {"between"})
        btw = d["between"]
        if not isinstance(btw, list) or len(btw) != 2:
            raise doc.err(f"{k}.between", f"expected [room, room], got {btw!r}")
        for j, rn in enumerate(btw):
            if rn not in by_room:
                raise doc.err(f"{k}.between[{j}]", f"{rn!r} is not a room in this scene{did_you_mean(str(rn), room_names)}")
        width = _num(doc, f"{k}.width", d.get("width", 1.0), positive=True, most=MAX_SIZE)
        seg = shared_wall(by_room[btw[0]].rect, by_room[btw[1]].rect)
        if seg is None:
            raise doc.err(f"{k}.between", f"rooms {btw[0]!r} and {btw[1]!r} share no wall")
        length = seg[2]
        off = d.get("offset")
        offv = None if off is None else _num(doc, f"{k}.offset", off)
        c = length / 2 if offv is None else offv
        if c - width / 2 < 0.05 or c + width / 2 > length - 0.05:
            raise doc.err(k, f"the doorway (centre {c:.2f} m, width {width:.2f} m) does not fit in the "
                             f"{length:.2f} m wall shared by {btw[0]!r} and {btw[1]!r}")
        doors.append(Door((btw[0], btw[1]), offv, width))
    if len(rooms) > 1:
        _check_connected(doc, rooms, doors)

    locations: list[Location] = []
    for i, entry in enumerate(_list(doc, "locations", top)):
        k = f"locations[{i}]"
        _check_keys(doc, k, entry, {"name", "class", "room", "pose", "size", "color"}, {"name", "class", "pose", "size"})
        lname = unique(f"{k}.name", _str(doc, f"{k}.name", entry["name"]))
        cls = _cls(doc, f"{k}.class", entry["class"], "l")
        x, y, yaw = _pose(doc, f"{k}.pose", entry["pose"])
        size = _vec3(doc, f"{k}.size", entry["size"], positive=True, most=MAX_SIZE)
        if "room" in entry:
            rn = _str(doc, f"{k}.room", entry["room"])
            if rn not in by_room:
                raise doc.err(f"{k}.room", f"{rn!r} is not a room in this scene{did_you_mean(rn, room_names)}")
        else:
            found = [r.name for r in rooms if r.contains(x, y)]
            if not found:
                raise doc.err(f"{k}.pose", f"({x}, {y}) is in no room")
            rn = found[0]
        if not by_room[rn].contains(x, y):
            raise doc.err(f"{k}.pose", f"({x}, {y}) is not inside room {rn!r} (rect {list(by_room[rn].rect)})")
        color = _color(doc, f"{k}.color", entry["color"]) if "color" in entry else default_location_color(cls)
        locations.append(Location(lname, cls, rn, (x, y, math.radians(yaw)), size, color))
    loc_names = [loc.name for loc in locations]
    by_loc = {loc.name: loc for loc in locations}

    objects: list[SceneObject] = []
    for i, o in enumerate(_list(doc, "objects", top)):
        k = f"objects[{i}]"
        _check_keys(doc, k, o, {"name", "class", "on", "in", "size", "color", "offset", "arrives"}, {"name", "class"})
        oname = unique(f"{k}.name", _str(doc, f"{k}.name", o["name"]))
        cls = _cls(doc, f"{k}.class", o["class"], "o")
        rels = [r for r in RELATIONS if r in o]
        if len(rels) != 1:
            raise doc.err(k, f"give exactly one of 'on: LOCATION' or 'in: LOCATION' (got {rels or 'neither'})")
        rel = rels[0]
        ln = _str(doc, f"{k}.{rel}", o[rel])
        if ln not in by_loc:
            raise doc.err(f"{k}.{rel}", f"{ln!r} is not a location in this scene{did_you_mean(ln, loc_names)}")
        if rel == "in" and container_kind(by_loc[ln].cls) is None:
            raise doc.err(f"{k}.in", f"{ln!r} ({by_loc[ln].cls}) is a surface, not a container: use 'on: {ln}'")
        o_size = _vec3(doc, f"{k}.size", o["size"], positive=True, most=MAX_SIZE) if "size" in o else None
        o_color = _color(doc, f"{k}.color", o["color"]) if "color" in o else None
        offset = _vec2(doc, f"{k}.offset", o["offset"], most=MAX_SIZE) if "offset" in o else None
        arrives = o.get("arrives", 1)
        if isinstance(arrives, bool) or not isinstance(arrives, int) or arrives < 1:
            raise doc.err(f"{k}.arrives", f"expected the learning session (an integer >= 1) at whose start the "
                                          f"object is in the home, got {arrives!r}")
        objects.append(SceneObject(oname, cls, ln, rel, o_size, o_color, offset, arrives))

    d = _check_keys(doc, "dock", top["dock"], {"pose", "room"}, {"pose"})
    dx, dy, dyaw = _pose(doc, "dock.pose", d["pose"])
    drooms = [r.name for r in rooms if r.contains(dx, dy)]
    if not drooms:
        raise doc.err("dock.pose", f"({dx}, {dy}) is in no room")
    dock = Dock((dx, dy, math.radians(dyaw)), drooms[0])
    seed = top.get("seed")
    spec = SceneSpec(name, rooms, doors, locations, objects, dock, wall_h, wall_t, Path(path),
                     seed if isinstance(seed, int) else None)
    _check_geometry(doc, spec)
    return spec


def _overlap(a: tuple, b: tuple) -> bool:
    return min(a[2], b[2]) - max(a[0], b[0]) > 1e-6 and min(a[3], b[3]) - max(a[1], b[1]) > 1e-6


def shared_wall(a: tuple, b: tuple) -> tuple[str, float, float, float] | None:
    """The wall two rooms share: (axis, fixed coordinate, length, low end) or None.

    axis "x" means the wall runs along x at y = fixed; "y" runs along y at x = fixed.
    """
    eps = 1e-6
    for fa, fb in ((a[2], b[0]), (a[0], b[2])):
        if abs(fa - fb) < eps:
            lo, hi = max(a[1], b[1]), min(a[3], b[3])
            if hi - lo > eps:
                return ("y", fa, hi - lo, lo)
    for fa, fb in ((a[3], b[1]), (a[1], b[3])):
        if abs(fa - fb) < eps:
            lo, hi = max(a[0], b[0]), min(a[2], b[2])
            if hi - lo > eps:
                return ("x", fa, hi - lo, lo)
    return None


def door_wall(a: tuple, b: tuple) -> tuple[str, float, float, float]:
    """The wall a door's two rooms share (:func:`shared_wall`); ValueError when they share none
    (:func:`parse_scene` refuses such a door, so only a scene built by hand can have one)."""
    wall = shared_wall(a, b)
    if wall is None:
        raise ValueError(f"rooms {a} and {b} share no wall for a door")
    return wall


def _check_connected(doc: _Doc, rooms: list[Room], doors: list[Door]) -> None:
    adj: dict[str, set[str]] = {r.name: set() for r in rooms}
    for d in doors:
        adj[d.rooms[0]].add(d.rooms[1])
        adj[d.rooms[1]].add(d.rooms[0])
    seen, todo = {rooms[0].name}, [rooms[0].name]
    while todo:
        for n in adj[todo.pop()]:
            if n not in seen:
                seen.add(n)
                todo.append(n)
    cut = [r.name for r in rooms if r.name not in seen]
    if cut:
        raise doc.err("doors", f"rooms {cut} cannot be reached from {rooms[0].name!r}: add a door")


def _check_geometry(doc: _Doc, spec: SceneSpec) -> None:
    """Furniture inside its room and not overlapping; reachable fronts are checked at build."""
    from bt_robot.world.layout import footprint, polygons_overlap

    for i, loc in enumerate(spec.locations):
        room = spec.room(loc.room)
        x0, y0, x1, y1 = room.rect
        t = spec.wall_thickness / 2
        for (px, py) in footprint(loc):
            if not (x0 + t - 1e-3 <= px <= x1 - t + 1e-3 and y0 + t - 1e-3 <= py <= y1 - t + 1e-3):
                raise doc.err(f"locations[{i}].pose", f"{loc.name!r} (size {list(loc.size)}) sticks out of "
                                                      f"room {room.name!r} through a wall")
        for j in range(i):
            m = spec.locations[j]
            if polygons_overlap(footprint(loc), footprint(m)):
                raise doc.err(f"locations[{i}].pose", f"{loc.name!r} overlaps {m.name!r}")
    dx, dy = spec.dock.pose[0], spec.dock.pose[1]
    for loc in spec.locations:
        if polygons_overlap(footprint(loc), [(dx - 0.01, dy - 0.01), (dx + 0.01, dy - 0.01), (dx + 0.01, dy + 0.01), (dx - 0.01, dy + 0.01)]):
            raise doc.err("dock.pose", f"({dx}, {dy}) is on {loc.name!r}: the dock must stand on free floor")


def default_location_color(cls: str) -> tuple[float, float, float]:
    """The colour a piece of furniture of class ``cls`` gets when the scene gives none."""
    table = {"fridge.l": (0.9, 0.9, 0.92), "sink.l": (0.75, 0.75, 0.78), "sinkbasin.l": (0.9, 0.9, 0.95),
             "bed.l": (0.55, 0.6, 0.8), "sofa.l": (0.5, 0.2, 0.2), "toilet.l": (0.95, 0.95, 0.95),
             "bathtub.l": (0.95, 0.95, 0.97), "countertop.l": (0.45, 0.45, 0.5), "shelf.l": (0.55, 0.4, 0.25),
             "garbagecan.l": (0.3, 0.3, 0.3), "armchair.l": (0.35, 0.5, 0.35)}
    return table.get(cls, (0.6, 0.45, 0.3))


def load_scene(path: str | Path) -> SceneSpec:
    """The scene in the file ``path``, validated; SceneError for a missing, too big or wrong file."""
    p = Path(path)
    if not p.exists():
        raise SceneError(p, None, "no such scene file (see scenes/ for examples)")
    if p.is_dir():
        raise SceneError(p, None, "is a directory; give a scene file (.yaml)")
    if p.stat().st_size > MAX_SCENE_BYTES:
        raise SceneError(p, None, f"{p.stat().st_size:,} bytes; a scene file may have at most {MAX_SCENE_BYTES:,}")
    try:
        with p.open("rb") as fh:  # at most one byte past the cap: a device such as /dev/zero has no size
            data = fh.read(MAX_SCENE_BYTES + 1)
        if len(data) > MAX_SCENE_BYTES:
            raise SceneError(p, None, f"more than {MAX_SCENE_BYTES:,} bytes; a scene file may have at most "
                                      f"{MAX_SCENE_BYTES:,}")
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = exc.object[: exc.start].count(b"\n") + 1
        raise SceneError(p, line, f"not UTF-8 text (byte 0x{exc.object[exc.start]:02x}); a scene is a YAML text file") from None
    except OSError as exc:
        raise SceneError(p, None, f"cannot read: {exc.strerror}") from None
    return parse_scene(text, p)


def _fmt_color(c: tuple[float, float, float]) -> str:
    return "#" + "".join(f"{round(max(0, min(1, x)) * 255):02x}" for x in c)


def _r(v: float) -> float:
    return round(float(v), 3)


def scene_to_dict(spec: SceneSpec) -> dict:
    """The scene as plain data, as a scene file writes it."""
    d: dict[str, Any] = {"name": spec.name}
    if spec.seed is not None:
        d["seed"] = spec.seed
    d["wall_height"] = spec.wall_height
    d["wall_thickness"] = spec.wall_thickness
    d["rooms"] = [{"name": r.name, "class": r.cls, "rect": [_r(v) for v in r.rect], "color": _fmt_color(r.color)}
                  for r in spec.rooms]
    d["doors"] = []
    for dr in spec.doors:
        e: dict[str, Any] = {"between": list(dr.rooms), "width": dr.width}
        if dr.offset is not None:
            e["offset"] = _r(dr.offset)
        d["doors"].append(e)
    d["locations"] = [{"name": loc.name, "class": loc.cls, "room": loc.room,
                       "pose": [_r(loc.pose[0]), _r(loc.pose[1]), _r(math.degrees(loc.pose[2]))],
                       "size": [_r(v) for v in loc.size], "color": _fmt_color(loc.color)} for loc in spec.locations]
    objs = []
    for o in spec.objects:
        e = {"name": o.name, "class": o.cls, o.relation: o.location}
        if o.size is not None:
            e["size"] = [_r(v) for v in o.size]
        if o.color is not None:
            e["color"] = _fmt_color(o.color)
        if o.offset is not None:
            e["offset"] = [_r(v) for v in o.offset]
        if o.arrives != 1:
            e["arrives"] = o.arrives
        objs.append(e)
    d["objects"] = objs
    d["dock"] = {"pose": [_r(spec.dock.pose[0]), _r(spec.dock.pose[1]), _r(math.degrees(spec.dock.pose[2]))]}
    return d


class _Flow(list):
    pass


def save_scene(spec: SceneSpec, path: str | Path) -> None:
    """Write the scene to ``path`` as YAML that :func:`load_scene` reads back."""
    d = scene_to_dict(spec)

    class Dumper(yaml.SafeDumper):
        pass

    def flow_list(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
        flow = all(not isinstance(x, (dict, list)) for x in data)
        return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)

    Dumper.add_representer(list, flow_list)
    header = ("# bt-robot scene file (format: docs/world.md). Poses are [x, y, yaw in degrees],\n"
              "# sizes [width, depth, height] in metres; a location's front faces its local -y.\n")
    Path(path).write_text(header + yaml.dump(d, Dumper=Dumper, sort_keys=False, width=120))
