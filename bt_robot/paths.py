"""Where the project's data lives (ontology, household graph, scenes, robot models)."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ONTOLOGY_DIR = ROOT / "ontology"
DATA_DIR = ROOT / "data"
THOR_U_DIR = DATA_DIR / "thor_u"
SCENES_DIR = ROOT / "scenes"
MODELS_DIR = ROOT / "models"
