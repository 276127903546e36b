#!/usr/bin/env bash
# Builds the HSS ParaView plugin (Filters/ParaView) against Debian's ParaView
# 5.11 SDK and runs commands (pvbatch, pvpython, mpirun ... pvbatch) that load it.
#
#   scripts/paraview-plugin.sh build DIR            build; last line = plugin file
#   scripts/paraview-plugin.sh [--dir DIR] run -- COMMAND [ARGS...]
#   HSS_PARAVIEW_DIR=DIR scripts/paraview-plugin.sh run -- COMMAND [ARGS...]
#   (run without a DIR uses build/paraview, where the ctest entries build it)
#
# Debian's python3-paraview conflicts with python3-vtk9 (which libvtk9-dev
# needs), yet ParaView's CMake package and pvbatch need its files. The system
# is never changed: the package is unpacked into DIR/root, and every command
# runs in a private mount namespace where DIR/root/usr overlays /usr and
# ParaView's vtkmodules hide VTK 9.1's. Outside it, /usr/bin/python3 still
# imports VTK 9.1. Inside it, run only ParaView programs: never VTK 9.1's.
# Idempotent and quiet: logs go to DIR/*.log and are shown only on failure.
# In `run`, HSS_PARAVIEW_PLUGIN names the plugin file (for LoadPlugin); the
# paraview GUI gets it auto-loaded through PV_PLUGIN_PATH.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"

usage() {
  sed -n '2,9s/^# \{0,1\}//p' "$0" >&2
  exit 2
}

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

# paraview-dev brings pvbatch and the SDK (with its bundled VTK 9.2); the Qt
# svg/xmlpatterns packages are needed by find_package(ParaView); mpirun.
pv_packages=(paraview paraview-dev libqt5svg5-dev qtxmlpatterns5-dev-tools
  mpi-default-bin mpi-default-dev cmake ninja-build g++ libtet1.5-dev libglm-dev
  python3-numpy)

install_missing() {
  local missing=() p
  for p in "${pv_packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if ((${#missing[@]})); then
    echo "paraview-plugin: installing ${missing[*]}" >&2
    $SUDO apt-get update -qq
    # --no-install-recommends: python3-paraview (a Recommends of paraview)
    # would have to remove python3-vtk9.
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq \
      --no-install-recommends "${missing[@]}" >/dev/null
  fi
}

# Unpacks python3-paraview (same version as paraview) into $root.
unpack_python_paraview() {
  local version stamp debs
  version="$(dpkg-query -W -f='${Version}' paraview)"
  stamp="$root/.python3-paraview-$version"
  [ -e "$stamp" ] && return 0
  debs="$dir/debs"
  rm -rf "$root" && mkdir -p "$root" "$debs"
  if ! ls "$debs"/python3-paraview_*.deb >/dev/null 2>&1; then
    (cd "$debs" && apt-get download -qq "python3-paraview=$version" >"$dir/download.log" 2>&1) || {
      cat "$dir/download.log" >&2
      exit 1
    }
  fi
  dpkg -x "$debs"/python3-paraview_*.deb "$root"
  touch "$stamp"
}

# Runs "$@" in a private mount namespace where $root/usr overlays /usr.
in_namespace() {
  local pyvtk=/usr/lib/python3/dist-packages/vtkmodules
  local unshare=(unshare -m --propagation private)
  if [ "$(id -u)" -ne 0 ]; then unshare=(unshare -r -m --propagation private); fi
  "${unshare[@]}" /bin/sh -c '
    set -e
    root="$1"; pyvtk="$2"; shift 2
    mount -t overlay overlay -o "lowerdir=$root/usr:/usr" /usr
    mount --bind "$root$pyvtk" "$pyvtk"
    exec "$@"' sh "$root" "$pyvtk" "$@"
}

plugin_file() {
  local f="$dir/build/hss-plugin-path.txt"
  [ -s "$f" ] && cat "$f"
}

cmd_build() {
  install_missing
  unpack_python_paraview
  local bdir="$dir/build"
  mkdir -p "$bdir"
  if ! in_namespace cmake -S "$here/Filters/ParaView" -B "$bdir" -G Ninja \
    -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 \
    >"$dir/configure.log" 2>&1; then
    cat "$dir/configure.log" >&2
    echo "paraview-plugin: configure failed (log: $dir/configure.log)" >&2
    exit 1
  fi
  if ! in_namespace cmake --build "$bdir" -j "${HSS_PARAVIEW_JOBS:-2}" >"$dir/build.log" 2>&1; then
    tail -n 60 "$dir/build.log" >&2
    echo "paraview-plugin: build failed (log: $dir/build.log)" >&2
    exit 1
  fi
  local so
  so="$(plugin_file)" || { echo "paraview-plugin: no plugin path in $bdir" >&2; exit 1; }
  [ -f "$so" ] || { echo "paraview-plugin: $so was not built" >&2; exit 1; }
  echo "$so"
}

cmd_run() {
  local so
  so="$(plugin_file)" || {
    echo "paraview-plugin: no plugin in $dir: run 'scripts/paraview-plugin.sh build $dir' first" >&2
    exit 1
  }
  [ -d "$root/usr" ] || { echo "paraview-plugin: $root is missing: build first" >&2; exit 1; }
  ((${#@})) || usage
  # Scripts load the plugin once with LoadPlugin(os.environ["HSS_PARAVIEW_PLUGIN"]):
  # a plugin that PV_PLUGIN_PATH auto-loaded and LoadPlugin loads again makes
  # ParaView report "Plugin load failed". The GUI gets it through PV_PLUGIN_PATH.
  export HSS_PARAVIEW_PLUGIN="$so"
  if [ "$(basename "$1")" = paraview ]; then
    export PV_PLUGIN_PATH="$(dirname "$so")${PV_PLUGIN_PATH:+:$PV_PLUGIN_PATH}"
  fi
  in_namespace "$@"
}

dir="${HSS_PARAVIEW_DIR:-}"
while (($#)); do
  case "$1" in
    --dir) dir="$2"; shift 2 ;;
    --dir=*) dir="${1#--dir=}"; shift ;;
    build)
      shift
      (($#)) && { dir="$1"; shift; }
      [ -n "$dir" ] || usage
      mkdir -p "$dir"; dir="$(cd "$dir" && pwd)"; root="$dir/root"
      cmd_build
      exit 0 ;;
    run)
      shift
      [ "${1:-}" = "--" ] && shift
      [ -n "$dir" ] || dir="$here/build/paraview"
      [ -d "$dir" ] || { echo "paraview-plugin: $dir does not exist: build first" >&2; exit 1; }
      dir="$(cd "$dir" && pwd)"; root="$dir/root"
      cmd_run "$@"
      exit $? ;;
    *) usage ;;
  esac
done
usage
