#!/usr/bin/env bash
# One-shot, idempotent set-up: system packages (Vulkan driver, Chromium), then .venv.
# Called by `make run` / `make test` when .venv is missing or older than pyproject.toml.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
VENV=.venv

bash scripts/setup-system.sh

if [ ! -x "$VENV/bin/python" ]; then
    echo "[setup] creating $VENV"
    "$PY" -m venv "$VENV"
fi
PIP="$VENV/bin/python -m pip"
$PIP install --quiet --upgrade pip
echo "[setup] torch==2.13.0 (CPU wheel) first, so nothing pulls a CUDA build"
$PIP install --quiet "torch==2.13.0"
echo "[setup] bt-robot with its test extras"
$PIP install --quiet -e ".[test]"
# sapien depends on opencv-python, we use opencv-python-headless: both own cv2/.
# Remove both, then install the headless wheel alone, so cv2 is always the same files.
HEADLESS_SPEC=$($VENV/bin/python - <<'PY'
import re, tomllib
deps = tomllib.load(open("pyproject.toml", "rb"))["project"]["dependencies"]
print(next(d for d in deps if d.startswith("opencv-python-headless")))
PY
)
$PIP uninstall --quiet -y opencv-python opencv-python-headless >/dev/null 2>&1 || true
$PIP install --quiet --no-deps "$HEADLESS_SPEC"
$VENV/bin/python -c "import cv2, torch, sapien, rdflib, py_trees, viser; print('[setup] imports ok: cv2', cv2.__version__, 'torch', torch.__version__, 'sapien', sapien.__version__)"
bash scripts/check-render.sh "$VENV/bin/python" || true
