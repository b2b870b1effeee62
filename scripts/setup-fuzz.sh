#!/usr/bin/env bash
# The extra Debian packages of the fuzz targets (scripts/fuzz.sh): clang and its libFuzzer
# runtime. Does nothing when they are present. Usage: scripts/setup-fuzz.sh (root or sudo).
set -euo pipefail
bash "$(dirname "$0")/setup.sh"
packages=(clang libclang-rt-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "setup-fuzz: installing ${missing[*]}" >&2
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
