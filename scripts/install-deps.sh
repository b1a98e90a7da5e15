#!/usr/bin/env bash
# Idempotent: installs the Debian packages of the given lists (default: scripts/packages.txt)
# that are missing. `scripts/install-deps.sh packages.txt packages-test.txt` for the tests.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
lists=("$@")
((${#lists[@]})) || lists=(packages.txt)
pkgs=()
for l in "${lists[@]}"; do
  [ -f "$l" ] || l="$here/$l"
  mapfile -t -O "${#pkgs[@]}" pkgs < <(grep -v '^\s*#' "$l" | grep -v '^\s*$')
done
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#pkgs[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${#missing[@]} missing packages: ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
