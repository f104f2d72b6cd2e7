#!/usr/bin/env bash
# Installs what rigtwin needs to build and test on Debian 12, only where missing.
# Used by both README set-up commands and by CI. Runs apt-get as root (or via sudo).
set -euo pipefail
PKGS=(cmake ninja-build g++ pkg-config sqlite3
      libeigen3-dev libsqlite3-dev libboost-dev libspdlog-dev libfmt-dev
      libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
      libjs-chart.js  # Chart.js, built into the live monitor's page (monitor/)
      libnlopt-cxx-dev  # the calibration's surrogate and the optimiser (twin/)
      libhdf5-dev  # `rigtwin export hdf5` (db/): one file for Python (h5py) and Matlab users
      libgtest-dev libgmock-dev libbenchmark-dev
      help2man  # man pages from --help (cmake/RigtwinMan.cmake)
      dpkg-dev  # dpkg-shlibdeps: the .deb's Depends (cmake/RigtwinInstall.cmake)
      pybind11-dev python3-dev  # the Python module rigtwin (python/, docs/python.md)
      python3-numpy python3-pandas  # its arrays, and the tests of it and of docs/python.md
      e2fsprogs mount)  # mkfs.ext4 and loop mounts: the read-only file system fault tests
if [[ "${RIGTWIN_EXTRA_PKGS:-}" != "" ]]; then read -r -a extra <<<"$RIGTWIN_EXTRA_PKGS"; PKGS+=("${extra[@]}"); fi
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then exit 0; fi
echo "install-deps: installing ${missing[*]}" >&2
SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
