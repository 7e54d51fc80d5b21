#!/usr/bin/env bash
# Installs what infermod needs on Debian 12 (apt packages, a Python venv with the pinned PyPI
# packages) and builds everything: core library, CLI, tests, Python module and add-on zip.
# Safe to run again; later runs only rebuild what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

echo "== apt packages"
as_root apt-get update -qq
as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
  $(grep -v '^#' scripts/apt-packages.txt) > /dev/null

echo "== Python venv (.venv) with requirements-dev.txt"
[ -x .venv/bin/python ] || /usr/bin/python3.11 -m venv .venv
.venv/bin/python -m pip install -q --disable-pip-version-check -r requirements-dev.txt

echo "== build (Release) and add-on zip"
/usr/bin/python3.11 build_addon.py
