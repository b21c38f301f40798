#!/usr/bin/env bash
# Installs every Debian 12 package livgo needs and provides rtklib.h (see DESIGN.md "RTKLIB").
# Idempotent: installs only what is missing, runs `apt-get update` only when a package is
# missing and the lists are stale or empty, and refetches the header only when the installed
# librtklib1 version changes. Works as root or through sudo.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

# One package per line, grouped by what needs it. Later modules add their packages here.
packages=(
  # toolchain
  build-essential cmake ccache pkg-config xz-utils time bc
  # core
  libeigen3-dev libyaml-cpp-dev libspdlog-dev libfmt-dev libcli11-dev nlohmann-json3-dev
  # GNSS (RTKLIB library + rnx2rtkp reference tools)
  librtklib-dev librtklib1 rtklib
  # simulator: ray casting, JPEG images, ROS1 bags (+ Debian's python rosbag as the
  # independent reader in tests), geodesy
  libembree-dev libopencv-dev librosbag-storage-dev libsensor-msgs-dev
  libstd-msgs-dev python3-rosbag python3-genmsg python3-sensor-msgs
  libgeographiclib-dev libproj-dev
  # estimator tools: PLY/PCD point-cloud readers (`livgo lidar register`)
  libpcl-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  # the service: HTTP, job archive; the web UI's browser test (Chromium driven by
  # playwright-core from npm, see scripts/vendor_web.sh) and the load benchmark
  libcpp-httplib-dev libsqlite3-dev libzip-dev chromium wrk curl
  # plotting (eval) via Debian's python
  python3 python3-numpy python3-matplotlib
)

if [ "$(id -u)" -eq 0 ]; then
  sudo=()
elif command -v sudo >/dev/null 2>&1; then
  sudo=(sudo)
else
  echo "setup.sh: need root or sudo to install packages" >&2
  exit 1
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

apt_update_if_needed() {
  # Lists older than a day, or none at all, are refreshed once.
  local lists=/var/lib/apt/lists
  if [ -z "$(find "$lists" -maxdepth 1 -name '*Packages*' -mtime -1 2>/dev/null | head -n 1)" ]; then
    echo "setup.sh: apt-get update"
    "${sudo[@]}" apt-get update -q
  fi
}

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup.sh: installing ${missing[*]}"
  apt_update_if_needed
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup.sh: all ${#packages[@]} packages present"
fi

# Node.js + npm for the web UI's vendored three.js and its browser test: the machine image may
# bring its own Node.js (whose npm is built in), which Debian's npm package would conflict with,
# so Debian's are installed only when there is no node at all.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "setup.sh: installing nodejs npm"
  apt_update_if_needed
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -q --no-install-recommends nodejs npm
fi

# rtklib.h: Debian ships libRTKLib.so without its header. Take src/rtklib.h from the Debian
# source package of exactly the installed version, through a private deb-src list so the
# machine's own apt sources stay untouched.
"$root/scripts/fetch_rtklib_header.sh"
