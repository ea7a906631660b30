#!/usr/bin/env bash
# Says whether SAPIEN finds a Vulkan device here (it renders on the CPU through lavapipe).
PY=${1:-.venv/bin/python}
"$PY" - <<'PY'
import sys
try:
    import sapien
    sapien.Scene()
    print("[setup] SAPIEN found a rendering device")
except Exception as exc:  # noqa: BLE001
    print(f"[setup] SAPIEN cannot render here: {exc}\n"
          "        install Mesa >= 24.3 (mesa-vulkan-drivers; Debian 12: from bookworm-backports)",
          file=sys.stderr)
    sys.exit(1)
PY
