#!/usr/bin/env bash
# README's second command: set up, build, run every test (release build under
# Xvfb, then the non-rendering tests again with ASan+UBSan, then the tests
# labelled `threads` with ThreadSanitizer).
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
  -DHSS_ONLY="Core;Meshing;Collision;Deformation;Cutting;Response;HapticDevice;Data"
(cd build-asan && ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --output-on-failure -j "$jobs" -LE "rendering|python|benchmark|paraview" --timeout 900)
# The ThreadSanitizer pass: the threaded parts (haptic loop, shared memory
# server, the headless app) built with -fsanitize=thread, then the tests
# labelled `threads`. Any TSan report fails its test (exitcode). The app
# renders offscreen with VTK under X, hence xvfb-run. Meshing is there because
# Data (`hss data`, the HSSData fixture) needs it; no Python. Only the
# programs those tests run are built (`ctest -N -L threads` lists them; a
# program missing from this list makes its test fail as not found).
HSS_BUILD_TARGETS="hss hss-app hssPhysicsRunnerTest hssXpbdParallelTest hssHapticExchangeTest \
  hssHapticLoopTest hssHapticShmTest" \
bash scripts/build.sh build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHSS_TSAN=ON \
  -DHSS_WRAP_PYTHON=OFF \
  -DHSS_ONLY="Core;Meshing;Collision;Deformation;Cutting;Response;Widgets;HapticDevice;Data"
# Uninstrumented libraries run without threads of their own: VTK's SMP tools
# sequentially (its TBB backend), Mesa's llvmpipe rasterising on the calling
# thread and without its shader disk cache queue (TSan sees none of their
# locking). Testing/tsan.supp covers Qt and GLib.
(cd build-tsan && \
  TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:exitcode=66:suppressions=$here/Testing/tsan.supp" \
  VTK_SMP_BACKEND_IN_USE=Sequential LP_NUM_THREADS=0 MESA_SHADER_CACHE_DISABLE=true \
  xvfb-run -a -s '-screen 0 1280x1024x24 -noreset' \
  ctest -L threads --output-on-failure -j "$jobs" --timeout 900)
echo "test: all passed"
