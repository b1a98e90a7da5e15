#!/usr/bin/env bash
# Regenerates the node catalogue in README.md from the node specs (`patina nodes --markdown`).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=${PATINA_BIN:-$root/build/patina}
cat_md=$("$bin" nodes --markdown)
/usr/bin/python3 - "$root/README.md" "$cat_md" <<'PY'
import sys
path, cat = sys.argv[1], sys.argv[2] + "\n"
s = open(path).read()
b, e = "<!-- catalogue:begin -->\n", "<!-- catalogue:end -->"
i, j = s.index(b) + len(b), s.index(e)
open(path, "w").write(s[:i] + cat + s[j:])
PY
echo "README.md catalogue updated"
