#!/usr/bin/env bash
# Create (or refresh) the Python virtual environment .venv at the repository root with the
# pinned packages of tests/python/requirements.txt, then print the path of the venv's python.
#
#   .venv/bin/python is then used as:  "$(scripts/python-env.sh)" -m pytest tests/python
#
# Idempotent: a stamp inside .venv holds a hash of requirements.txt (and of the interpreter
# version); when it matches, nothing is installed and only the python path is printed.
# Progress messages go to stderr so that stdout carries the path alone.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$repo_root/.venv"
requirements="$repo_root/tests/python/requirements.txt"
stamp="$venv/.requirements.sha256"
python="${PYTHON:-python3}"

say() { echo "python-env: $*" >&2; }

command -v "$python" >/dev/null 2>&1 || { say "error: $python not found"; exit 1; }
[ -f "$requirements" ] || { say "error: $requirements is missing"; exit 1; }

# What the installed environment must correspond to: the requirements and the interpreter.
wanted="$( { cat "$requirements"; "$python" -c 'import sys; print(sys.version)'; } | sha256sum | cut -d' ' -f1)"

if [ -x "$venv/bin/python" ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$wanted" ]; then
    echo "$venv/bin/python"
    exit 0
fi

# Debian's python3 ships venv without ensurepip; the python3-venv package brings it.
if ! "$python" -c 'import ensurepip, venv' >/dev/null 2>&1; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        say "installing python3-venv with apt-get"
        export DEBIAN_FRONTEND=noninteractive
        apt-get update -qq >&2
        apt-get install -y -qq python3-venv >&2
    else
        say "error: '$python -m venv' needs ensurepip: install the python3-venv package (as root)"
        exit 1
    fi
fi

# A venv whose interpreter changed is rebuilt from scratch; one that is only out of date is
# updated in place (pip installs exactly the pinned versions).
if [ -d "$venv" ] && ! "$venv/bin/python" -c 'import sys' >/dev/null 2>&1; then
    say "removing a broken $venv"
    rm -rf "$venv"
fi
if [ ! -x "$venv/bin/python" ]; then
    say "creating $venv"
    "$python" -m venv "$venv" >&2
fi

say "installing $(basename "$requirements") into $venv"
rm -f "$stamp"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip >&2
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$requirements" >&2
echo "$wanted" > "$stamp"

echo "$venv/bin/python"
