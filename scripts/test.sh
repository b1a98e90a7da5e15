#!/usr/bin/env bash
# Quick start 2: install what is missing, build, run the whole test suite (viewer tests
# need an X server: they run under xvfb-run).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/install-deps.sh" packages.txt packages-test.txt packages-collections.txt
"$root/scripts/build.sh"
cd "$root/build"
xvfb-run -a -s "-screen 0 1600x1200x24" ctest --output-on-failure -j "$(nproc)" --timeout 300
