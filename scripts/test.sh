#!/usr/bin/env bash
# README's second command: set up, build, run every test (release build under
# Xvfb, then the non-rendering tests again with ASan+UBSan).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
bash scripts/setup-deps.sh
jobs="$(nproc)"
bash scripts/build.sh build
(cd build && xvfb-run -a -s '-screen 0 1280x1024x24 -noreset' ctest --output-on-failure -j "$jobs" --timeout 600)
# The sanitizer pass builds only what its tests use: no Python, no Qt app, no
# rendering module.
bash scripts/build.sh build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHSS_SANITIZE=ON \
  -DHSS_WRAP_PYTHON=OFF -DHSS_BUILD_APP=OFF -DHSS_RENDERING_TESTS=OFF \
  -DHSS_ONLY="Meshing;Collision;Deformation;Response;HapticDevice;Data"
(cd build-asan && ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --output-on-failure -j "$jobs" -LE "rendering|python|benchmark|paraview" --timeout 900)
echo "test: all passed"
