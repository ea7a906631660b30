#!/usr/bin/env bash
# System packages the project needs, installed only where missing:
#  - a Vulkan driver SAPIEN can render with on the CPU: Mesa lavapipe >= 24.3
#    (Debian 12: bookworm-backports; Debian 13 and later: main);
#  - Chromium and ChromeDriver for the browser tests.
# A machine that already has what is needed is left untouched.
set -euo pipefail

if [ "$(id -u)" -ne 0 ]; then
    SUDO=sudo
    command -v sudo >/dev/null || { echo "[setup] not root and no sudo: install mesa-vulkan-drivers (>= 24.3), libvulkan1, chromium, chromium-driver by hand" >&2; exit 0; }
else
    SUDO=
fi
command -v apt-get >/dev/null || { echo "[setup] no apt-get: install a Vulkan driver (Mesa >= 24.3 lavapipe or a GPU driver) and Chromium yourself" >&2; exit 0; }

need=()
mesa_ver=$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers 2>/dev/null || true)
mesa_ok=0
if [ -n "$mesa_ver" ] && dpkg --compare-versions "$mesa_ver" ge 24.3; then mesa_ok=1; fi
dpkg-query -W -f='${Status}' libvulkan1 2>/dev/null | grep -q "install ok installed" || need+=(libvulkan1)
command -v chromium >/dev/null || need+=(chromium)
command -v chromedriver >/dev/null || need+=(chromium-driver)
# small things SAPIEN and Chromium's headless mode load at run time
for p in libegl1 libgl1 fonts-dejavu-core; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done

if [ "$mesa_ok" = 1 ] && [ ${#need[@]} -eq 0 ]; then
    echo "[setup] system packages present (mesa-vulkan-drivers $mesa_ver)"
    exit 0
fi

. /etc/os-release
export DEBIAN_FRONTEND=noninteractive
if [ "$mesa_ok" = 0 ] && [ "${VERSION_CODENAME:-}" = bookworm ]; then
    if ! grep -rqs "bookworm-backports" /etc/apt/sources.list /etc/apt/sources.list.d/; then
        echo "[setup] adding bookworm-backports to apt's sources (for Mesa >= 24.3)"
        echo "deb http://deb.debian.org/debian bookworm-backports main" | $SUDO tee /etc/apt/sources.list.d/bookworm-backports.list >/dev/null
    fi
fi
echo "[setup] apt-get update"
$SUDO apt-get update -qq
if [ ${#need[@]} -gt 0 ]; then
    echo "[setup] installing ${need[*]}"
    $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi
if [ "$mesa_ok" = 0 ]; then
    if [ "${VERSION_CODENAME:-}" = bookworm ]; then
        echo "[setup] installing mesa-vulkan-drivers from bookworm-backports"
        $SUDO apt-get install -y -qq --no-install-recommends -t bookworm-backports mesa-vulkan-drivers >/dev/null
    else
        echo "[setup] installing mesa-vulkan-drivers"
        $SUDO apt-get install -y -qq --no-install-recommends mesa-vulkan-drivers >/dev/null
    fi
    echo "[setup] mesa-vulkan-drivers $(dpkg-query -W -f='${Version}' mesa-vulkan-drivers)"
fi
