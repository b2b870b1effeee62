#!/usr/bin/env bash
# The extra Debian packages of the fuzz targets (scripts/fuzz.sh): clang and its libFuzzer
# runtime, besides the build's. Does nothing when they are present. Usage: scripts/setup-fuzz.sh (root or sudo).
set -euo pipefail
exec bash "$(dirname "$0")/setup.sh" --fuzz
