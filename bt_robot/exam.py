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
more of the home. :func:`open_exam` draws a new run's exams and writes them to ``RUN_DIR/exam``
with the digest of what they were drawn from (``source.json``); a resumed run reads them back
from there and refuses a data set, scene or prior that changed since.

The ranking filter of both exams (:func:`truth_filter`) is the household's truth, the data set's
splits and the scene's facts, never what the robot's KB holds: a false fact the robot was taught
counts against it on its exam, as it should, instead of being filtered out.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from bt_robot.errors import UserError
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
    digest: str = ""  # sha256 of what the exams were drawn from (exam_digest); "" when not known

    @property
    def withheld(self) -> frozenset[Triple]:
        """What no person teaches: both exams and the validation split."""
        return frozenset(self.general) | frozenset(self.valid) | frozenset(self.home)

    def write(self, folder: Path) -> None:
        """``folder/home.tsv``, ``general.tsv``, ``valid.tsv``: the exams as a run records them;
        ``folder/source.json``: their sizes and the digest of what they were drawn from."""
        from bt_robot import atomic
        from bt_robot.tsv import write_tsv

        for name in ("home", "general", "valid"):
            write_tsv(Path(folder) / f"{name}.tsv", getattr(self, name))
        atomic.write_json(Path(folder) / SOURCE, {"digest": self.digest, "home_pool": self.home_pool,
                                                  "scene_shown": self.scene_shown})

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
               share: float, seed: int, digest: str = "") -> Exam:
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
                len((valid_ | test_) & scene), digest)


SOURCE = "source.json"
"""The file of ``RUN_DIR/exam`` that says what the exams were drawn from (:meth:`Exam.write`)."""


def exam_digest(object_classes: Iterable[str], scene_facts: Iterable[Triple], train: Iterable[Triple],
                valid: Iterable[Triple], test: Iterable[Triple], prior: Iterable[Triple],
                share: float, seed: int) -> str:
    """sha256 of everything :func:`build_exam` draws from (sets sorted, so order does not count)."""
    h = hashlib.sha256()
    for part in (sorted(set(object_classes)), *(sorted(set(x)) for x in (scene_facts, train, valid, test, prior))):
        h.update(json.dumps(part).encode())
        h.update(b"\0")
    h.update(f"{share!r}|{seed}".encode())
    return h.hexdigest()


def read_exam(folder: Path) -> Exam:
    """The exams a run wrote to ``folder`` (``RUN_DIR/exam``), as they are there."""
    folder = Path(folder)
    src = folder / SOURCE
    meta = json.loads(src.read_text()) if src.is_file() else {}
    home, general, valid = (tuple(Exam.read_split(folder, n)) for n in ("home", "general", "valid"))
    return Exam(general, valid, home, int(meta.get("home_pool", 0)), int(meta.get("scene_shown", 0)),
                str(meta.get("digest", "")))


def open_exam(folder: Path, resume: bool, object_classes: Iterable[str], scene_facts: Iterable[Triple],
              train: Iterable[Triple], valid: Iterable[Triple], test: Iterable[Triple], prior: Iterable[Triple],
              share: float, seed: int) -> Exam:
    """A run's exams. A new run (or a resumed one that never wrote them): drawn by
    :func:`build_exam` and written to ``folder``. A resumed run: read back from ``folder``, after
    checking that the data set, scene, prior, share and seed are those they were drawn from (a
    :class:`UserError` naming the file if not: a changed data set would examine the run on facts
    it may have been taught). A run written before ``source.json`` existed is checked by drawing
    its exams again and comparing them with the files."""
    folder = Path(folder)
    classes = list(object_classes)
    scene, train_, valid_, test_, prior_ = (list(x) for x in (scene_facts, train, valid, test, prior))
    digest = exam_digest(classes, scene, train_, valid_, test_, prior_, share, seed)
    if not (resume and (folder / "home.tsv").is_file()):
        exam = build_exam(classes, scene, train_, valid_, test_, prior_, share, seed, digest=digest)
        folder.mkdir(parents=True, exist_ok=True)
        exam.write(folder)
        return exam
    stored = read_exam(folder)
    if stored.digest and stored.digest != digest:
        raise UserError(f"{folder / SOURCE}: this run's exams were drawn from another data set, scene or prior "
                        f"(digest {stored.digest[:12]}, now {digest[:12]}); resume it with the data it started "
                        "with, or start a new run")
    if not stored.digest:  # written before source.json: the exams drawn again must be the files
        again = build_exam(classes, scene, train_, valid_, test_, prior_, share, seed, digest=digest)
        for name in ("home", "general", "valid"):
            if set(getattr(again, name)) != set(getattr(stored, name)):
                raise UserError(f"{folder / (name + '.tsv')}: differs from the exam the data set gives now "
                                f"({len(getattr(stored, name))} triples there, {len(getattr(again, name))} now): "
                                "the data set, scene or prior changed since the run started; resume it with "
                                "the data it started with, or start a new run")
        from bt_robot import atomic

        atomic.write_json(folder / SOURCE, {"digest": digest, "home_pool": again.home_pool,
                                            "scene_shown": again.scene_shown})
        return Exam(stored.general, stored.valid, stored.home, again.home_pool, again.scene_shown, digest)
    return stored


def truth_filter(known_true: Iterable[Triple], exam: Exam) -> set[Triple]:
    """The filtered ranking's known-true triples: the household's truth (``known_true``: the data
    set's training split and the scene's facts) and the exams, never the KB's contents."""
    return set(known_true) | exam.withheld
