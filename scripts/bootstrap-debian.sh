#!/usr/bin/env bash
# Installs the Debian packages that building and testing the FMU need. A no-op when they are
# all there, so `cargo xtask` runs it every time. Needs root (or sudo) only when installing.
#
#   libclang-dev  bindgen in fmi-sys generates the FMI 2.0 C types from the official headers
#   gcc           compiles the C header check (fmi2Functions.h + our cbindgen header)
#   valgrind      the memory tests of the C boundary
set -euo pipefail

packages=(libclang-dev gcc valgrind)
missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

if ! command -v apt-get >/dev/null 2>&1; then
    echo "bootstrap: please install ${missing[*]} (this script knows only Debian's apt-get)" >&2
    exit 1
fi
sudo=()
if [ "$(id -u)" != 0 ]; then
    command -v sudo >/dev/null 2>&1 || { echo "bootstrap: run as root, or install ${missing[*]}" >&2; exit 1; }
    sudo=(sudo)
fi
echo "bootstrap: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq >&2
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
