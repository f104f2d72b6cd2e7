#!/usr/bin/env bash
# README command 1: install what is missing, build (Release, build/rigtwin), run the main job
# on its embedded defaults in ./rigtwin-demo/ (bundled log, virtual rig, local SQLite file).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target rigtwin
./build/rigtwin demo "$@"
