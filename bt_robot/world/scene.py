"""The scene model: rooms, walls and doorways, furniture (locations), objects, a dock.

Pure Python. A scene file (YAML) is parsed into a :class:`SceneSpec` and validated; every
problem is reported as a :class:`~bt_robot.errors.DataFileError` naming the file, the line
and the key path (``objects[3].on``) with what would be right. See ``docs/world.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bt_robot.errors import DataFileError, UnknownNameError, UserError, closest

ROOM_CLASSES = ("kitchen.r", "living_room.r", "bedroom.r", "bathroom.r")
RELATIONS = ("on", "in")
# Locations whose "in" is an open-front box (cabinet-like) or an open-top basin.
FRONT_CONTAINERS = {"cabinet.l", "drawer.l", "fridge.l", "microwave.l", "safe.l",
                    "coffeemachine.l", "dresser.l", "shelf.l", "toaster.l"}
BASIN_CONTAINERS = {"sink.l", "sinkbasin.l", "bathtub.l", "bathtubbasin.l", "toilet.l",
                    "garbagecan.l", "cart.l", "pot.l", "pan.l", "mug.l", "cup.l", "bowl.l",
                    "laundryhamper.l", "box.l", "towelholder.l", "toiletpaperhanger.l"}


def container_kind(cls: str) -> str | None:
    """"front", "basin" or None (a plain surface) for a location class."""
    if cls in FRONT_CONTAINERS:
        return "front"
    if cls in BASIN_CONTAINERS:
        return "basin"
    return None


Color = tuple[float, float, float]


@dataclass(frozen=True)
class Room:
    """An axis-aligned room of the home."""

    name: str  # instance, e.g. "kitchen_1"
    cls: str  # household-graph class, e.g. "kitchen.r"
    rect: tuple[float, float, float, float]  # x0, y0, x1, y1 (metres, axis-aligned)
    color: Color = (0.85, 0.85, 0.8)  # floor colour

    @property
    def center(self) -> tuple[float, float]:
        """The middle of the room's floor."""
        x0, y0, x1, y1 = self.rect
        return ((x0 + x1) / 2, (y0 + y1) / 2)

    def contains(self, x: float, y: float) -> bool:
        """Whether (x, y) is inside the room or on its edge."""
        x0, y0, x1, y1 = self.rect
        return x0 <= x <= x1 and y0 <= y <= y1


@dataclass(frozen=True)
class Door:
    """A doorway in the wall two rooms share."""

    rooms: tuple[str, str]  # the two rooms it joins (they must share a wall)
    offset: float | None = None  # centre along the shared wall from its low end; None = middle
    width: float = 1.0


@dataclass(frozen=True)
class Location:
    """A piece of furniture: a surface things rest on, or a container they are in."""

    name: str  # "countertop_1"
    cls: str  # "countertop.l"
    room: str  # room instance
    pose: tuple[float, float, float]  # x, y (centre of footprint), yaw (radians; front = local -y)
    size: tuple[float, float, float]  # sx (width), sy (depth), sz (height) in metres
    color: Color = (0.6, 0.45, 0.3)

    @property
    def container(self) -> str | None:
        """Its kind of container (None for a surface)."""
        return container_kind(self.cls)


@dataclass(frozen=True)
class SceneObject:
    """A household object resting on or in a piece of furniture."""

    name: str  # "mug_2"
    cls: str  # "mug.o"
    location: str  # furniture instance
    relation: str  # "on" | "in"
    size: tuple[float, float, float] | None = None  # None = class default
    color: Color | None = None  # None = class default
    offset: tuple[float, float] | None = None  # placement in the support's frame; None = auto
    arrives: int = 1  # the learning session at whose start it is in the home (1: from the start)


@dataclass(frozen=True)
class Dock:
    """Where the robot parks to charge."""

    pose: tuple[float, float, float]  # x, y, yaw where the robot parks to charge
    room: str


@dataclass(frozen=True)
class Fact:
    """One ground-truth fact about an instance (for the simulated human and scoring)."""

    head: str  # instance, e.g. "mug_2"
    relation: str  # household-graph relation: ObjOnLoc, ObjInLoc, ObjInRoom, LocInRoom, InstanceOf
    tail: str  # instance or class


@dataclass
class SceneSpec:
    """A home: rooms, doors, furniture, objects and the dock; its ground truth too."""

    name: str
    rooms: list[Room]
    doors: list[Door]
    locations: list[Location]
    objects: list[SceneObject]
    dock: Dock
    wall_height: float = 2.4
    wall_thickness: float = 0.1
    source: Path | None = None
    seed: int | None = None  # set when generated
    _by_name: dict[str, Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self._by_name = {r.name: r for r in self.rooms}
        self._by_name.update({loc.name: loc for loc in self.locations})
        self._by_name.update({o.name: o for o in self.objects})

    def relocate(self, name: str, location: str, relation: str = "on") -> SceneObject:
        """Move an object to another location (in place); the ground truth follows."""
        old = self.object(name)
        loc = self.location(location)
        if relation not in RELATIONS:
            raise UserError(f"relation must be 'on' or 'in', not {relation!r}")
        if relation == "in" and loc.container is None:
            raise UserError(f"{location!r} ({loc.cls}) is a surface, not a container: use relation 'on'")
        new = SceneObject(old.name, old.cls, location, relation, old.size, old.color, None, old.arrives)
        self.objects[self.objects.index(old)] = new
        self._by_name[name] = new
        return new

    # -- look-ups ---------------------------------------------------------------------
    def room(self, name: str) -> Room:
        """The room called ``name``; UnknownNameError offering the closest names."""
        return self._named(name, Room, "room", self.rooms)

    def location(self, name: str) -> Location:
        """The location called ``name``; UnknownNameError offering the closest names."""
        return self._named(name, Location, "location", self.locations)

    def object(self, name: str) -> SceneObject:
        """The object called ``name``; UnknownNameError offering the closest names."""
        return self._named(name, SceneObject, "object", self.objects)

    def _named(self, name: str, typ: type, kind: str, items: list) -> Any:
        """The item called ``name`` if it is a ``typ``; else an error offering the closest names."""
        x = self._by_name.get(name)
        if not isinstance(x, typ):
            raise UnknownNameError(kind, name, [i.name for i in items])
        return x

    def room_at(self, x: float, y: float) -> Room | None:
        """The room that contains (x, y), or None."""
        for r in self.rooms:
            if r.contains(x, y):
                return r
        return None

    def room_of_object(self, name: str) -> str:
        """The room the object called ``name`` is in."""
        return self.location(self.object(name).location).room

    def classes(self) -> set[str]:
        """Every household-graph class in the scene (rooms, furniture, objects)."""
        return {r.cls for r in self.rooms} | {loc.cls for loc in self.locations} | {o.cls for o in self.objects}

    # -- ground truth -----------------------------------------------------------------
    def ground_truth(self) -> list[Fact]:
        """Every instance fact: class membership, where each object and location is."""
        facts: list[Fact] = []
        for r in self.rooms:
            facts.append(Fact(r.name, "InstanceOf", r.cls))
        for loc in self.locations:
            facts.append(Fact(loc.name, "InstanceOf", loc.cls))
            facts.append(Fact(loc.name, "LocInRoom", loc.room))
        for o in self.objects:
            facts.append(Fact(o.name, "InstanceOf", o.cls))
            facts.append(Fact(o.name, "ObjOnLoc" if o.relation == "on" else "ObjInLoc", o.location))
            facts.append(Fact(o.name, "ObjInRoom", self.location(o.location).room))
        return facts

    def class_facts(self) -> set[tuple[str, str, str]]:
        """The ground truth lifted to classes: (mug.o, ObjOnLoc, countertop.l) ..."""
        cls = {n: x.cls for n, x in self._by_name.items()}
        out = set()
        for f in self.ground_truth():
            if f.relation != "InstanceOf":
                out.add((cls[f.head], f.relation, cls[f.tail]))
        return out

    def summary(self) -> str:
        """A few lines on the scene: counts, each room's furniture and what is on or in it."""
        known = thor_u_entities()
        unknown = sorted({o.cls for o in self.objects} - known) if known else []
        lines = [f"scene {self.name!r}: {len(self.rooms)} rooms, {len(self.doors)} doors, "
                 f"{len(self.locations)} locations, {len(self.objects)} objects "
                 f"({len({o.cls for o in self.objects})} classes)"]
        for r in self.rooms:
            locs = [loc for loc in self.locations if loc.room == r.name]
            objs = [o for o in self.objects if self.location(o.location).room == r.name]
            lines.append(f"  {r.name} ({r.cls}) {r.rect[2]-r.rect[0]:.1f}x{r.rect[3]-r.rect[1]:.1f} m: "
                         f"{len(locs)} locations, {len(objs)} objects")
            for loc in locs:
                held = [f"{o.name}({o.relation})" for o in self.objects if o.location == loc.name]
                lines.append(f"    {loc.name} ({loc.cls}): {', '.join(held) if held else '-'}")
        lines.append(f"  dock in {self.dock.room} at ({self.dock.pose[0]:.2f}, {self.dock.pose[1]:.2f})")
        if unknown:
            lines.append(f"  classes unknown to THOR_U: {', '.join(unknown)}")
        later = sorted({o.arrives for o in self.objects if o.arrives > 1})
        for n in later:
            lines.append(f"  arriving at the start of session {n}: "
                         + ", ".join(f"{o.name} ({o.relation} {o.location})" for o in self.objects if o.arrives == n))
        return "\n".join(lines)


_THOR: set[str] | None = None


def thor_u_entities() -> set[str]:
    """Entity names of the household graph (empty if its file is missing)."""
    global _THOR
    if _THOR is None:
        from bt_robot.paths import THOR_U_DIR

        path = THOR_U_DIR / "all.tsv"
        ents: set[str] = set()
        if path.exists():
            from bt_robot.tsv import read_tsv

            for _, (h, _r, t) in read_tsv(path):
                ents.update((h, t))
        _THOR = ents
    return _THOR


def instance_prefix(cls: str) -> str:
    return cls.rsplit(".", 1)[0]


class SceneError(DataFileError):
    """A wrong scene file: the file, the line and the key path."""


def _err(path: object, line: int | None, key: str, msg: str) -> SceneError:
    return SceneError(path, line, f"{key}: {msg}" if key else msg)


def did_you_mean(name: str, known: list[str]) -> str:
    c = closest(name, known, n=1, cutoff=0.5)
    return f"; did you mean {c[0]!r}?" if c else ""


__all__ = [
    "Room", "Door", "Location", "SceneObject", "Dock", "Fact", "SceneSpec", "SceneError",
    "ROOM_CLASSES", "RELATIONS", "container_kind", "thor_u_entities", "UserError",
]


def resolve_scene(name: str) -> Path:
    """A scene file path, or the name of a file in scenes/ (``default``, ``small``, ...)."""
    from bt_robot.paths import SCENES_DIR

    p = Path(name)
    if p.exists():
        return p
    for ext in (".yaml", ".yml", ".toml"):
        cand = SCENES_DIR / f"{name}{ext}"
        if cand.exists():
            return cand
    known = sorted(f.stem for f in SCENES_DIR.glob("*.y*ml"))
    raise UserError(f"scene {name!r}: no such file, and not a scene in {SCENES_DIR} ({', '.join(known)})")


def load_scene(path: str | Path) -> SceneSpec:
    """Parse and validate a scene file (YAML)."""
    from bt_robot.world.scene_io import load_scene as _load

    return _load(path)


def save_scene(spec: SceneSpec, path: str | Path) -> None:
    from bt_robot.world.scene_io import save_scene as _save

    _save(spec, path)


def generate_scene(seed: int, **kwargs: Any) -> SceneSpec:
    """Sample a consistent apartment from the household graph (see :mod:`generate`)."""
    from bt_robot.world.generate import generate_scene as _gen

    return _gen(seed, **kwargs)
