#!/usr/bin/env bash
# Counts the public API as rustdoc lists it (target/doc/gltf_pace/all.html,
# from `cargo doc --no-deps`) and fails when it outgrows a screen: more
# than 60 items, or more than 5 of them constants.
#
#   bash scripts/api_size.sh          (after cargo doc --no-deps)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
page=$root/target/doc/gltf_pace/all.html
[ -f "$page" ] || { echo "api_size: $page missing; run cargo doc --no-deps first" >&2; exit 1; }
python3 - "$page" <<'PY'
import re, sys
html = open(sys.argv[1], encoding="utf-8").read()
sections = re.findall(r'<h3 id="(\w+)">.*?</h3><ul class="all-items">(.*?)</ul>', html, re.S)
counts = {name: len(re.findall(r'<a href=', body)) for name, body in sections}
total = sum(counts.values())
print("public API: %d items (%s)" % (total, ", ".join("%s %d" % kv for kv in counts.items())))
if total == 0:
    sys.exit("api_size: no items found; has rustdoc's all.html changed shape?")
if total > 60 or counts.get("constants", 0) > 5:
    sys.exit("api_size: more than 60 items or 5 constants")
PY
