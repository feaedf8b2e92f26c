#!/usr/bin/env bash
# One-time (and idempotent) set-up for mvltl on Debian/Ubuntu:
#   1. installs the Debian packages the C++ build needs, only those that are missing;
#   2. creates .venv (Python >= 3.10) if it is missing or broken;
#   3. installs into it the PyPI packages named in pyproject.toml (build-system requires,
#      project dependencies, the extras: "test rl" by default).
# A second run with nothing changed touches no network: apt is asked only when dpkg-query
# reports a package missing, pip only when pyproject.toml (or this script) changed since the
# stamp .venv/.deps-stamp was written.
#
# Environment knobs: MVLTL_PYTHON=/path/to/python3 picks the interpreter for a new .venv;
# MVLTL_SETUP=demo sets up only what `make demo` runs (no OMPL, Boost or Catch2, which only the
# C++ tests and the OMPL benchmark use; the "demo" extra instead of "test rl": no Ray, Spot,
# TensorBoard or ONNX); MVLTL_EXTRAS chooses the optional-dependency groups (default: "test rl",
# with MVLTL_SETUP=demo "demo"). The stamp lists the requirements installed, so a demo set-up
# after a full one does nothing.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
VENV="$ROOT/.venv"
STAMP="$VENV/.deps-stamp"
MODE="${MVLTL_SETUP:-full}"
case "$MODE" in
  full) EXTRAS="${MVLTL_EXTRAS:-test rl}" ;;
  demo) EXTRAS="${MVLTL_EXTRAS:-demo}" ;;
  *) echo "[setup] error: MVLTL_SETUP must be full or demo, got '$MODE'" >&2; exit 2 ;;
esac

log() { printf '[setup] %s\n' "$*"; }

# ---------------------------------------------------------------- Debian packages
APT_PACKAGES=(
  build-essential
  libeigen3-dev        # linear algebra
  libfcl-dev           # collision checking
  libnanoflann-dev     # k-d tree: nearest / near queries of the planner
  nlohmann-json3-dev   # plan / spec JSON
  libyaml-cpp-dev      # spec YAML
  libpng-dev           # PNG occupancy grid maps (spec key map)
  graphviz             # `dot`: make demo draws the automata as PNG
)
if [ "$MODE" = full ]; then
  APT_PACKAGES+=(
    libompl-dev        # RRT* baseline of the planner benchmark (built only when OMPL is found)
    libboost-serialization-dev libboost-filesystem-dev libboost-system-dev   # OMPL's CMake config links these
    catch2             # C++ tests (v2 on Debian 12)
  )
fi

is_installed() {
  [ "$(dpkg-query -W -f='${Status}' "$1" 2>/dev/null || true)" = "install ok installed" ]
}

pick_python() {
  if [ -n "${MVLTL_PYTHON:-}" ]; then echo "$MVLTL_PYTHON"; return; fi
  local c
  for c in python3.11 python3.12 python3.13 python3.10 python3; do
    if command -v "$c" >/dev/null 2>&1 && "$c" -c 'import sys; sys.exit(sys.version_info < (3, 10))' 2>/dev/null; then
      command -v "$c"; return
    fi
  done
  echo python3
}

PY="$(pick_python)"

venv_ok() {
  [ -x "$VENV/bin/python" ] && "$VENV/bin/python" -c 'import sys, pip; sys.exit(sys.version_info < (3, 10))' >/dev/null 2>&1
}

missing=()
if command -v dpkg-query >/dev/null 2>&1; then
  for p in "${APT_PACKAGES[@]}"; do
    is_installed "$p" || missing+=("$p")
  done
  if ! venv_ok; then
    # A Debian python3 without python3-venv cannot make a venv with pip (no ensurepip).
    if ! "$PY" -c 'import venv, ensurepip' >/dev/null 2>&1; then
      is_installed python3-venv || missing+=(python3-venv)
    fi
  fi
  # The Python module needs the interpreter's headers (Python.h).
  if ! "$PY" -c 'import os, sysconfig, sys; sys.exit(not os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h")))' >/dev/null 2>&1; then
    is_installed python3-dev || missing+=(python3-dev)
  fi
else
  log "dpkg-query not found: not a Debian/Ubuntu system; install by hand: ${APT_PACKAGES[*]}"
fi

if [ "${#missing[@]}" -gt 0 ]; then
  log "installing Debian packages: ${missing[*]}"
  SUDO=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null 2>&1 || { echo "[setup] error: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
    SUDO=(sudo)
  fi
  export DEBIAN_FRONTEND=noninteractive
  "${SUDO[@]}" apt-get -o DPkg::Lock::Timeout=300 update
  "${SUDO[@]}" apt-get -o DPkg::Lock::Timeout=300 install -y --no-install-recommends "${missing[@]}"
else
  log "Debian packages: all present"
fi

# ---------------------------------------------------------------- virtual environment
if ! venv_ok; then
  [ -e "$VENV" ] && { log "removing broken $VENV"; rm -rf "$VENV"; }
  log "creating $VENV with $PY ($("$PY" -V 2>&1))"
  "$PY" -m venv "$VENV"
fi

# ---------------------------------------------------------------- PyPI packages
# The stamp: line 1 a hash of what decides the requirements (pyproject.toml, this script, the
# interpreter), then the requirements installed under it. Up to date: same hash, and every
# requirement wanted now is among them.
if ! "$VENV/bin/python" -c 'import tomllib' >/dev/null 2>&1; then
  "$VENV/bin/python" -m pip install -q tomli    # Python 3.10 has no tomllib
fi
want_hash="$( { cat pyproject.toml scripts/setup.sh; "$VENV/bin/python" -V 2>&1; } | sha256sum | cut -d' ' -f1)"
reqs_text="$(EXTRAS="$EXTRAS" "$VENV/bin/python" - <<'EOF'
import os
try:
    import tomllib
except ModuleNotFoundError:
    import tomli as tomllib
with open("pyproject.toml", "rb") as f:
    d = tomllib.load(f)
reqs = list(d["build-system"]["requires"]) + list(d["project"].get("dependencies", []))
opt = d["project"].get("optional-dependencies", {})
for extra in os.environ["EXTRAS"].split():
    if extra not in opt:
        raise SystemExit(f"[setup] error: pyproject.toml has no optional-dependency group {extra!r}")
    reqs += opt[extra]
seen = set()
for r in reqs:
    if r not in seen:
        seen.add(r)
        print(r)
EOF
)"
mapfile -t reqs <<< "$reqs_text"
have_hash=""
have_reqs=()
if [ -f "$STAMP" ]; then
  have_hash="$(head -n 1 "$STAMP")"
  mapfile -t have_reqs < <(tail -n +2 "$STAMP")
fi
missing_reqs=()
if [ "$want_hash" = "$have_hash" ]; then
  for r in "${reqs[@]}"; do
    printf '%s\n' "${have_reqs[@]}" | grep -qxF -- "$r" || missing_reqs+=("$r")
  done
else
  have_reqs=()
  missing_reqs=("${reqs[@]}")
fi
if [ "${#missing_reqs[@]}" -eq 0 ]; then
  touch "$STAMP"       # (make compares its time with pyproject.toml's)
  log "Python packages: up to date ($STAMP)"
  exit 0
fi

log "installing Python packages into .venv: ${missing_reqs[*]}"
"$VENV/bin/python" -m pip install -q --disable-pip-version-check "${missing_reqs[@]}"
{ echo "$want_hash"; printf '%s\n' "${have_reqs[@]}" "${missing_reqs[@]}" | grep -v '^$' | sort -u; } > "$STAMP.tmp"
mv "$STAMP.tmp" "$STAMP"
log "done"
