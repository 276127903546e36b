#!/usr/bin/env bash
# Configures and builds HSS into DIR (default: build). Extra args go to cmake.
# HSS_BUILD_TARGETS="a b ...": build only those targets (and what they need).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
dir="${1:-build}"; shift || true
cmake -S "$here" -B "$dir" -G Ninja -DPython3_EXECUTABLE=/usr/bin/python3 "$@" >/dev/null
read -r -a targets <<<"${HSS_BUILD_TARGETS:-}"
cmake --build "$dir" ${targets[@]+--target "${targets[@]}"}
