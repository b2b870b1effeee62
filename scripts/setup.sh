#!/usr/bin/env bash
# Installs the Debian packages dihedra needs; does nothing when they are all present.
# Usage: scripts/setup.sh           (run as root, or with sudo available)
#        scripts/setup.sh --report  also what the HTML report and its browser test need
#                                   (node + npm for three.js/esbuild/playwright-core, Chromium);
#                                   `make test` does not ask for them
#        scripts/setup.sh --fuzz    also clang and libFuzzer (scripts/setup-fuzz.sh, scripts/fuzz.sh)
set -euo pipefail
packages=(
  g++ cmake make ninja-build pkg-config
  libeigen3-dev libsuitesparse-dev libmetis-dev libopenblas0-pthread
  libtet1.5-dev tetgen
  libtinygltf-dev nlohmann-json3-dev libstb-dev
  libcli11-dev libfmt-dev doctest-dev zlib1g-dev
)
for option in "$@"; do
  case "$option" in
    --report)
      packages+=(nodejs chromium)
      # npm: Debian's package, unless a node that brings its own npm is installed
      command -v npm >/dev/null 2>&1 || packages+=(npm) ;;
    --fuzz) packages+=(clang libclang-rt-dev) ;;  # the libFuzzer targets (scripts/fuzz.sh)
    *) echo "setup: unknown option $option (known: --report, --fuzz)" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present" >&2
  exit 0
fi
echo "setup: installing ${missing[*]}" >&2
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done" >&2
