#!/usr/bin/env bash
# The main job: set up, build, and run the built-in default scene headless.
# Outputs go to ./out/default (or the directory given as $1).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
exec build/tools/lavaflow run assets/default.ini --out "${1:-out/default}"
