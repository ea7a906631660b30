"""The run's exams: facts that no teaching, training set or replay buffer ever contains.

Two exams, both filtered rank-based (MRR, Hits@10) as in the KGE literature:

- the **general exam**: THOR_U's test split, less the triples this home's scene shows (those
  belong to the home: the mug *is* in this kitchen, and its people may say so). Model selection
  and early stopping use THOR_U's valid split, less the same. The simulated person knows neither
  split: she answers "I don't know" to a question whose only true answers lie there, and never
  names such a tail.
- the **home exam**: a held-out share of this home's facts the prior lacks. The home's facts are
  what its people could teach the robot about the classes of the things in it (every object of
  the scene, later arrivals included): the household graph's training triples about those
  classes, and the scene's own facts lifted to classes. Nothing in the prior is ever held out.
  The robot may still *see* a held-out fact (a sighting is experience, not a taught fact), but
  no person tells it one.

:func:`build_exam` draws both for a scene, a prior and a seed. The same seed gives the same exam
to every relation rule or strategy compared on it; seeds differ, so a mean over seeds covers
more of the home.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from bt_robot.stable import stable_fraction

Triple = tuple[str, str, str]


@dataclass(frozen=True)
class Exam:
    """A run's exams, as :func:`build_exam` draws them."""

    general: tuple[Triple, ...]  # THOR_U test, less what the scene shows
    valid: tuple[Triple, ...]  # THOR_U valid, less what the scene shows (early stopping)
    home: tuple[Triple, ...]  # the home exam: a held-out share of the home's facts the prior lacks
    home_pool: int  # the home's facts the prior lacks (the home exam is drawn from these)
    scene_shown: int  # valid / test triples the scene shows (moved to the home)

    @property
    def withheld(self) -> frozenset[Triple]:
        """What no person teaches: both exams and the validation split."""
        return frozenset(self.general) | frozenset(self.valid) | frozenset(self.home)

    def write(self, folder: Path) -> None:
        """``folder/home.tsv``, ``general.tsv``, ``valid.tsv``: the exams as a run records them."""
        from bt_robot.tsv import write_tsv

        for name in ("home", "general", "valid"):
            write_tsv(Path(folder) / f"{name}.tsv", getattr(self, name))

    @staticmethod
    def read_split(folder: Path, name: str) -> list[Triple]:
        """One exam file a run wrote (``home``, ``general`` or ``valid``)."""
        from bt_robot.tsv import read_tsv

        return [t for _, t in read_tsv(Path(folder) / f"{name}.tsv")]

    def summary(self) -> str:
        """One line for the run's log: the exams' sizes."""
        return (f"exam: home {len(self.home)} facts (of the {self.home_pool} home facts the prior lacks), "
                f"general {len(self.general)} THOR_U test triples, valid {len(self.valid)}"
                + (f" ({self.scene_shown} valid / test triples this home shows moved to the home)" if self.scene_shown else ""))


def home_facts(object_classes: Iterable[str], household: Iterable[Triple]) -> set[Triple]:
    """The triples of ``household`` about the home's object classes: what its people can teach."""
    classes = set(object_classes)
    return {t for t in household if t[0] in classes}


def build_exam(object_classes: Iterable[str], scene_facts: Iterable[Triple], train: Iterable[Triple],
               valid: Iterable[Triple], test: Iterable[Triple], prior: Iterable[Triple],
               share: float, seed: int) -> Exam:
    """Both exams for one home (its object classes and class-level scene facts), the household
    graph's splits, the run's prior and ``seed``. The home exam is the ``ceil(share * pool)``
    facts of the pool with the smallest stable hash under ``seed`` (a fixed size for a fixed
    pool, whatever the seed)."""
    scene = set(scene_facts)
    valid_, test_ = set(valid), set(test)
    general = sorted(test_ - scene)
    valid_kept = sorted(valid_ - scene)
    pool = sorted(home_facts(object_classes, set(train) | scene) - set(prior) - set(general) - set(valid_kept))
    k = math.ceil(share * len(pool)) if share > 0 else 0
    home = sorted(sorted(pool, key=lambda t: stable_fraction(f"exam|{seed}|{'|'.join(t)}"))[:k])
    return Exam(tuple(general), tuple(valid_kept), tuple(home), len(pool),
                len((valid_ | test_) & scene))
