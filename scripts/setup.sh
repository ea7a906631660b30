#!/usr/bin/env bash
# One-shot, idempotent set-up: system packages (Vulkan driver, Chromium), then .venv.
# Called by `make run` / `make test` when .venv is missing or older than pyproject.toml.
#
# The venv is filled by one uv resolver run where the pinned CPU wheel of torch lies on this
# machine's disk (pip's find-links, /opt/wheels here): uv downloads and unpacks in parallel, which
# took the install from about 105 s (pip: torch, then the package, then the opencv swap) to about
# 50 s on a cold cache (docs/robot.md, "Set-up and suite timing"). Elsewhere pip does it as before.
# BT_ROBOT_INSTALLER=pip forces the pip path. BT_ROBOT_EXTRAS (default "test") names the package's
# extras to install: `make bench` sets "test,bench" (PyKEEN for the comparisons), through this same
# path, so that opencv-python is kept out there too.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
VENV=.venv
TORCH_VERSION=2.13.0
# uv reads none of pip's configuration: it is told where the torch wheel is; this release of uv
# has --excludes (sapien's opencv-python is left out of the resolution, see below)
UV_SPEC="uv==0.13.15"
WHEELS=${BT_ROBOT_WHEELS:-${PIP_FIND_LINKS:-/opt/wheels}}
EXTRAS=${BT_ROBOT_EXTRAS:-test}

bash scripts/setup-system.sh

if [ ! -x "$VENV/bin/python" ]; then
    echo "[setup] creating $VENV"
    "$PY" -m venv "$VENV"
fi
PIP="$VENV/bin/python -m pip"

torch_wheel=$(ls "$WHEELS"/torch-"$TORCH_VERSION"+cpu-*.whl 2>/dev/null | head -n 1 || true)
installer=${BT_ROBOT_INSTALLER:-uv}
if [ "$installer" = uv ] && [ -z "$torch_wheel" ]; then
    echo "[setup] no torch $TORCH_VERSION CPU wheel in $WHEELS: pip installs torch (uv would take a CUDA build)"
    installer=pip
fi
if [ "$installer" = uv ] && [ ! -x "$VENV/bin/uv" ]; then
    $PIP install --quiet "$UV_SPEC" || { echo "[setup] could not install $UV_SPEC: pip does the set-up" >&2; installer=pip; }
fi

if [ "$installer" = uv ]; then
    # sapien declares opencv-python, we use opencv-python-headless: both write cv2/. Excluding
    # opencv-python from the resolution installs the headless wheel alone, so cv2 is always its files
    # (and 76 MB less is downloaded). torch is pinned to the local CPU build in the same resolver
    # run: nothing can pull a CUDA build. uv does not byte-compile (pip does, all of site-packages:
    # about 80 CPU-seconds here); the import check below writes the .pyc files of what is imported.
    echo "[setup] uv: torch==$TORCH_VERSION+cpu (from $WHEELS) and bt-robot with its extras: $EXTRAS"
    "$VENV/bin/uv" pip install --quiet --python "$VENV/bin/python" --find-links "$WHEELS" \
        --excludes scripts/uv-excludes.txt "torch==$TORCH_VERSION+cpu" -e ".[$EXTRAS]"
    torch_got=$("$VENV/bin/python" -c "import importlib.metadata as m; print(m.version('torch'))")
    if [ "$torch_got" != "$TORCH_VERSION+cpu" ]; then
        echo "[setup] torch $torch_got was installed, not the CPU wheel $TORCH_VERSION+cpu: remove $VENV and run again with BT_ROBOT_INSTALLER=pip" >&2
        exit 1
    fi
else
    echo "[setup] pip: torch==$TORCH_VERSION (CPU wheel) first, so nothing pulls a CUDA build"
    $PIP install --quiet "torch==$TORCH_VERSION"
    echo "[setup] pip: bt-robot with its extras: $EXTRAS"
    $PIP install --quiet -e ".[$EXTRAS]"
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
fi
# The import check imports every module of the package and the test tools with bytecode writing on:
# where PYTHONDONTWRITEBYTECODE is set (it is in some shells here), nothing else would write a .pyc and
# every process would compile torch from source again (import torch took 1.5-2x as long).
env -u PYTHONDONTWRITEBYTECODE "$VENV/bin/python" - <<'PY'
import importlib, pkgutil
import cv2, torch, sapien, rdflib, py_trees, viser
import bt_robot
for mod in pkgutil.walk_packages(bt_robot.__path__, "bt_robot."):
    importlib.import_module(mod.name)
for name in ("matplotlib.pyplot", "ray", "optuna", "crowdkit.aggregation", "pytest", "xdist", "pytest_timeout",
             "hypothesis", "selenium.webdriver", "selenium.webdriver.chrome.service", "selenium.webdriver.common.by"):
    importlib.import_module(name)
print("[setup] imports ok: cv2", cv2.__version__, "torch", torch.__version__, "sapien", sapien.__version__)
PY
bash scripts/check-render.sh "$VENV/bin/python" || true
