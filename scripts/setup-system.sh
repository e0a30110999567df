#!/usr/bin/env bash
# Installs the Debian packages bartop needs, only when one is missing (EGL/GL for MuJoCo's
# offscreen renderer, libusb for open3d). Needs root or sudo the first time.
set -euo pipefail

# chromium (+ fonts) runs the console browser tests through Playwright.
packages=(libegl1 libgl1 libegl-mesa0 libgl1-mesa-dri libusb-1.0-0 chromium fonts-dejavu-core)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "bartop: installing system packages: ${missing[*]}"
if [ "$(id -u)" -eq 0 ]; then sudo=(); else sudo=(sudo); fi
if ! command -v apt-get >/dev/null; then
  echo "bartop: apt-get not found; install these yourself: ${missing[*]}" >&2
  exit 1
fi
"${sudo[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
