#!/usr/bin/env bash
# Quick start 1: install what is missing, build, run the default job (graphs/shape.yaml on
# the bundled bunny) and say where the report is.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/install-deps.sh" packages.txt
"$root/scripts/build.sh" --programs
cd "$root"
xvfb-run -a -s "-screen 0 1600x1200x24" "${PATINA_BUILD_DIR:-$root/build}/patina" run graphs/shape.yaml --out out/shape --render "$@"
