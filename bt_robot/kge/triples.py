"""Vocabularies and triples: string names <-> integer ids, TSV reading, growth.

A :class:`Vocabulary` only grows: a new name gets the next id and no id ever changes, so an
embedding row keeps meaning the same entity for the life of a model. :class:`TriplesFactory`
pairs an entity and a relation vocabulary with an ``(n, 3)`` id array, in the spirit of
PyKEEN's class of that name (TSV ``head<TAB>relation<TAB>tail`` in).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import TypeVar

import numpy as np

from bt_robot.errors import DataFileError, UnknownNameError, UserError

Triple = tuple[str, str, str]
T = TypeVar("T")


class Side(StrEnum):
    """The side of a triple a query asks for: its tail ``(h, r, ?)`` or its head ``(?, r, t)``."""

    TAIL = "tail"
    HEAD = "head"

    def pick(self, tail: T, head: T) -> T:
        """``tail`` on the tail side, ``head`` on the head side."""
        return tail if self is Side.TAIL else head


@dataclass
class Vocabulary:
    """An append-only list of names with a name -> id index."""

    kind: str = "entity"
    names: list[str] = field(default_factory=list)
    index: dict[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.names and not self.index:
            self.index = {n: i for i, n in enumerate(self.names)}

    def __len__(self) -> int:
        return len(self.names)

    def __contains__(self, name: object) -> bool:
        return name in self.index

    def add(self, names: Iterable[str]) -> list[str]:
        """Append the names not yet known (in first-seen order); return the new ones."""
        new: list[str] = []
        for n in names:
            if n not in self.index:
                self.index[n] = len(self.names)
                self.names.append(n)
                new.append(n)
        return new

    def id(self, name: str) -> int:
        """The id of ``name``; :class:`UnknownNameError` (with closest names) if unknown."""
        try:
            return self.index[name]
        except KeyError:
            raise UnknownNameError(self.kind, name, self.names) from None

    def ids(self, names: Iterable[str]) -> list[int]:
        """The ids of ``names`` (each must be known)."""
        return [self.id(n) for n in names]


def kind_of(entity: str) -> str | None:
    """An entity's kind from a short name suffix (``mug.o`` -> ``o``), or None if it has none."""
    stem, dot, suffix = entity.rpartition(".")
    return suffix if dot and stem and 0 < len(suffix) <= 3 else None


def unique_rows_counted(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``np.unique(a, axis=0, return_index=True, return_counts=True)`` of an ``(n, k)`` array of
    non-negative integers (id triples, ``(entity, query relation)`` pairs): the same rows in the
    same (lexicographic) order, the same first-occurrence indices and counts, by sorting one int64
    key per row instead of ``axis=0``'s row-as-record sort (several times faster on THOR_U's
    triples).  Other input (negative, or keys that would not fit in int64) goes to ``np.unique``."""
    sizes = [int(m) + 1 for m in a.max(0)] if a.ndim == 2 and a.size else []
    span = 1
    for m in sizes:
        span *= m
    if not sizes or a.dtype.kind not in "iu" or int(a.min()) < 0 or span >= 2 ** 63:
        rows, first, counts = np.unique(a, axis=0, return_index=True, return_counts=True)
        return rows, first, counts
    key = a[:, 0].astype(np.int64)
    for j in range(1, a.shape[1]):
        key = key * sizes[j] + a[:, j]
    _, first, counts = np.unique(key, return_index=True, return_counts=True)
    return a[first], first, counts


def unique_rows(a: np.ndarray) -> np.ndarray:
    """``np.unique(a, axis=0)`` of non-negative integer rows (see :func:`unique_rows_counted`)."""
    return unique_rows_counted(a)[0]


def load_tsv(path: str | Path) -> list[Triple]:
    """Read ``head<TAB>relation<TAB>tail`` lines; blank lines and ``#`` comments are skipped.

    Raises :class:`DataFileError` (file:line) on a wrong column count or an empty field,
    and when the file holds no triple at all.
    """
    from bt_robot.tsv import read_tsv

    triples = [t for _, t in read_tsv(path)]
    if not triples:
        raise DataFileError(Path(path), None, "empty split: the file holds no triple")
    return triples


def check_known(triples: Sequence[Triple], entities: Vocabulary, relations: Vocabulary, what: str) -> None:
    """Raise a :class:`UserError` naming the count and examples of unseen entities/relations."""
    bad_e = sorted({x for h, _, t in triples for x in (h, t) if x not in entities})
    bad_r = sorted({r for _, r, _ in triples if r not in relations})
    if not bad_e and not bad_r:
        return
    parts = []
    if bad_e:
        parts.append(f"{len(bad_e)} entit{'y' if len(bad_e) == 1 else 'ies'} never seen in training "
                     f"(e.g. {', '.join(map(repr, bad_e[:5]))})")
    if bad_r:
        parts.append(f"{len(bad_r)} relation(s) never seen in training (e.g. {', '.join(map(repr, bad_r[:5]))})")
    n_bad = sum(1 for h, r, t in triples if h not in entities or t not in entities or r not in relations)
    raise UserError(f"{what}: {n_bad} triple(s) use " + " and ".join(parts)
                    + "; an embedding can only rank entities it was trained on")


@dataclass
class TriplesFactory:
    """Entity and relation vocabularies plus the triples as an ``(n, 3)`` int64 id array."""

    entities: Vocabulary
    relations: Vocabulary
    mapped: np.ndarray

    @classmethod
    def from_labeled(cls, triples: Iterable[Triple], entities: Vocabulary | None = None,
                     relations: Vocabulary | None = None, grow: bool = True) -> TriplesFactory:
        """Build from ``(head, relation, tail)`` strings; grow the given vocabularies (or new ones)."""
        ents = entities if entities is not None else Vocabulary("entity")
        rels = relations if relations is not None else Vocabulary("relation")
        triples = list(triples)
        if grow:
            for h, r, t in triples:
                ents.add((h, t))
                rels.add((r,))
        else:
            check_known(triples, ents, rels, "triples")
        arr = np.array([[ents.index[h], rels.index[r], ents.index[t]] for h, r, t in triples],
                       dtype=np.int64).reshape(-1, 3)
        return cls(ents, rels, arr)

    @classmethod
    def from_path(cls, path: str | Path, entities: Vocabulary | None = None,
                  relations: Vocabulary | None = None, grow: bool = True) -> TriplesFactory:
        """The triples of a TSV file (:func:`load_tsv`), on these vocabularies (grown unless ``grow=False``)."""
        return cls.from_labeled(load_tsv(path), entities, relations, grow)

    @property
    def num_triples(self) -> int:
        """How many triples."""
        return int(self.mapped.shape[0])

    def labeled(self) -> list[Triple]:
        """The triples as names."""
        e, r = self.entities.names, self.relations.names
        return [(e[h], r[rr], e[t]) for h, rr, t in self.mapped.tolist()]
