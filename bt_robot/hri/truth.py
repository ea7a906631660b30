"""What a simulated person believes: the true tails of each (head, relation).

The union of the scene's ground truth lifted to classes (mug_2 on countertop_1 in kitchen_1 gives
(mug.o, ObjOnLoc, countertop.l), (mug.o, ObjInRoom, kitchen.r), (countertop.l, LocInRoom,
kitchen.r)) and the household graph's training split (``data/thor_u/train.tsv``). Scene facts are
kept apart as ``primary``: a person corrects the robot with what is in *this* home first.

``withheld`` holds the true tails a person never tells: the run's exams (:mod:`bt_robot.exam`).
She takes them for triples she does not hold (:meth:`HouseholdTruth.holds` is false for them),
so a guess of one is answered as any guess she does not hold is; a withheld tail is never named.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from bt_robot.errors import UserError

SceneFactTuple = tuple[str, str, str, str, str, str, str]
# (object_instance, object_cls, location_instance, location_cls, "on" | "in", room_instance, room_cls)


@dataclass
class HouseholdTruth:
    """The true tails of each (head, relation) a simulated person knows, and those withheld."""

    tails_of: dict[tuple[str, str], set[str]] = field(default_factory=dict)
    primary: dict[tuple[str, str], set[str]] = field(default_factory=dict)
    withheld: dict[tuple[str, str], set[str]] = field(default_factory=dict)

    # ---- building ------------------------------------------------------------------------------
    def add(self, head: str, relation: str, tail: str, primary: bool = False) -> None:
        """Makes (head, relation, tail) true (``primary``: this home's own)."""
        self.tails_of.setdefault((head, relation), set()).add(tail)
        if primary:
            self.primary.setdefault((head, relation), set()).add(tail)

    @classmethod
    def from_triples(cls, triples: Iterable[tuple[str, str, str]], primary: bool = False) -> "HouseholdTruth":
        """A truth holding ``triples``."""
        truth = cls()
        for h, r, t in triples:
            truth.add(h, r, t, primary)
        return truth

    @classmethod
    def from_scene_facts(cls, facts: Iterable[SceneFactTuple]) -> "HouseholdTruth":
        """Instance facts (object, its class, location, its class, on/in, room, its class) lifted to classes."""
        truth = cls()
        for n, fact in enumerate(facts):
            if len(fact) != 7:
                raise UserError(f"scene fact {n}: expected 7 fields (object, object_cls, location, location_cls, "
                                f"on|in, room, room_cls), got {fact!r}")
            _obj, obj_cls, _loc, loc_cls, rel, _room, room_cls = fact
            if rel not in ("on", "in"):
                raise UserError(f"scene fact {n}: relation {rel!r} must be 'on' or 'in'")
            truth.add(obj_cls, "ObjOnLoc" if rel == "on" else "ObjInLoc", loc_cls, primary=True)
            truth.add(obj_cls, "ObjInRoom", room_cls, primary=True)
            truth.add(loc_cls, "LocInRoom", room_cls, primary=True)
        return truth

    @classmethod
    def from_scene(cls, spec) -> "HouseholdTruth":
        """From a :class:`bt_robot.world.scene.SceneSpec` (its class-level ground truth)."""
        return cls.from_triples(spec.class_facts(), primary=True)

    @classmethod
    def from_tsv(cls, path: Path | str) -> "HouseholdTruth":
        """A household-graph file, ``head<TAB>relation<TAB>tail`` a line (read by the KB's TSV
        reader: blank and ``#`` lines skipped, a malformed line a :class:`DataFileError`)."""
        from bt_robot.kb.io import read_tsv

        path = Path(path)
        if not path.exists():
            raise UserError(f"{path}: household graph file missing")
        return cls.from_triples(triple for _, triple in read_tsv(path))

    @classmethod
    def household(cls, spec=None, graph: Path | str | None = None,
                  withheld: Iterable[tuple[str, str, str]] = ()) -> "HouseholdTruth":
        """The usual truth: a scene's (if given) united with the household graph file (default:
        THOR_U's training split; its valid and test splits are exams no person knows), less
        ``withheld`` (the run's exams: true, never told)."""
        from bt_robot.paths import THOR_U_DIR

        truth = cls.from_tsv(graph if graph is not None else THOR_U_DIR / "train.tsv")
        if spec is not None:
            truth = truth | cls.from_scene(spec)
        return truth.withhold(withheld)

    def withhold(self, triples: Iterable[tuple[str, str, str]]) -> "HouseholdTruth":
        """A copy in which ``triples`` are withheld: true, but never told."""
        out = self | HouseholdTruth()
        for h, r, t in triples:
            for table in (out.tails_of, out.primary):
                tails = table.get((h, r))
                if tails is not None:
                    tails.discard(t)
                    if not tails:
                        del table[(h, r)]
            out.withheld.setdefault((h, r), set()).add(t)
        return out

    def __or__(self, other: "HouseholdTruth") -> "HouseholdTruth":
        out = HouseholdTruth()
        for src in (self, other):
            for mine, theirs in ((out.tails_of, src.tails_of), (out.primary, src.primary),
                                 (out.withheld, src.withheld)):
                for key, tails in theirs.items():
                    mine.setdefault(key, set()).update(tails)
        return out

    def merged(self, other: "HouseholdTruth") -> "HouseholdTruth":
        """The union of two truths (same as ``self | other``)."""
        return self | other

    # ---- asking --------------------------------------------------------------------------------
    def tails(self, head: str, relation: str) -> set[str]:
        """The true tails of (head, relation) the person may tell."""
        return set(self.tails_of.get((head, relation), ()))

    def withheld_tails(self, head: str, relation: str) -> set[str]:
        """True tails of (head, relation) the person never tells (the exams)."""
        return set(self.withheld.get((head, relation), ()))

    def holds(self, head: str, relation: str, tail: str) -> bool:
        """Whether the person takes (head, relation, tail) for true."""
        return tail in self.tails_of.get((head, relation), ())

    def preferred_tails(self, head: str, relation: str) -> list[str]:
        """The true tails, this home's first, each group sorted (for deterministic choices)."""
        prim = sorted(self.primary.get((head, relation), ()))
        rest = sorted(self.tails(head, relation) - set(prim))
        return prim + rest

    def __len__(self) -> int:
        return sum(len(t) for t in self.tails_of.values())
