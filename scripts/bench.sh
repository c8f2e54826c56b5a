#!/usr/bin/env bash
# Whole-run benchmark: gltf-pace reparam against glTF-Transform's resample
# and gltfpack's 30 Hz resampling, on the same generated GLB, at three sizes.
#
#   bash scripts/bench.sh [WORKDIR]          (default WORKDIR: target/bench-run)
#
# Environment: BENCH_CHANNELS (default 200), BENCH_KEYS (keys per channel,
# default "2500 5000 10000"), BENCH_SEED (default 1), BENCH_VALIDATE=0 skips
# the glTF-Validator checks of the inputs and of gltf-pace's outputs.
#
# Each input is examples/gen_bench_asset: BENCH_CHANNELS nodes with a LINEAR
# translation and a LINEAR rotation channel sharing one time accessor, 32
# bytes per key and node (200 x 10,000 keys: 64 MB). Every tool runs under
# /usr/bin/time -v (wall clock and peak resident set size); the peers come
# pinned from bench/package-lock.json. Prints a markdown table and writes it
# to WORKDIR/results.md; the raw /usr/bin/time logs stay in WORKDIR.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$root/target/bench-run}
channels=${BENCH_CHANNELS:-200}
sizes=${BENCH_KEYS:-2500 5000 10000}
seed=${BENCH_SEED:-1}
validate=${BENCH_VALIDATE:-1}
mkdir -p "$work"
work=$(cd "$work" && pwd)

if [ ! -x /usr/bin/time ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        echo "installing GNU time (Debian package 'time')" >&2
        apt-get update -qq && apt-get install -y -qq time >/dev/null
    else
        echo "bench.sh: /usr/bin/time is missing; install GNU time (Debian: apt-get install time)" >&2
        exit 1
    fi
fi

echo "building release binaries" >&2
(cd "$root" && cargo build --release --quiet --bin gltf-pace --example gen_bench_asset)
pace=$root/target/release/gltf-pace
gen=$root/target/release/examples/gen_bench_asset

echo "installing the peers (bench/package-lock.json)" >&2
npm ci --prefix "$root/bench" --no-audit --no-fund --loglevel=error >/dev/null
gt=$root/bench/node_modules/.bin/gltf-transform
gp=$root/bench/node_modules/.bin/gltfpack
gt_version=$(node -p "require('$root/bench/node_modules/@gltf-transform/cli/package.json').version")
gp_version=$(node -p "require('$root/bench/node_modules/gltfpack/package.json').version")

if [ "$validate" = 1 ]; then
    npm ci --prefix "$root/tests/js" --no-audit --no-fund --loglevel=error >/dev/null
fi

# validate FILE...: fails unless the glTF-Validator reports 0 errors
check_valid() {
    [ "$validate" = 1 ] || return 0
    node "$root/tests/js/validate.mjs" "$@" | node -e '
        let bad = 0;
        for (const line of require("fs").readFileSync(0, "utf8").trim().split("\n")) {
            const r = JSON.parse(line);
            if (r.numErrors !== 0) { bad = 1; console.error(r.file + ": " + r.numErrors + " validator errors"); }
        }
        process.exit(bad);'
}

# timed NAME CMD...: runs CMD under /usr/bin/time -v into $work/NAME.time and
# sets $wall (seconds) and $rss (MB, 10^6 bytes)
timed() {
    local name=$1
    shift
    if ! /usr/bin/time -v -o "$work/$name.time" "$@" >"$work/$name.log" 2>&1; then
        echo "bench.sh: $name failed; see $work/$name.log" >&2
        cat "$work/$name.log" >&2
        exit 1
    fi
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {
        n = split($2, p, ":"); s = 0
        for (i = 1; i <= n; i++) s = s * 60 + p[i]
        printf "%.2f", s }' "$work/$name.time")
    rss=$(awk -F': ' '/Maximum resident set size/ { printf "%.0f", $2 * 1024 / 1e6 }' "$work/$name.time")
}

mb() { awk -v b="$(stat -c %s "$1")" 'BEGIN { printf "%.1f", b / 1e6 }'; }

table=$work/results.md
{
    echo "Machine: $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')), load average at start $(cut -d" " -f1-3 /proc/loadavg), $(date -u +%Y-%m-%d)."
    echo "gltf-pace $(cd "$root" && git rev-parse --short HEAD 2>/dev/null || echo '?') (default options), @gltf-transform/cli $gt_version, gltfpack $gp_version (npm), node $(node --version)."
    echo "Input: $channels nodes x K keys, LINEAR translation + LINEAR rotation sharing one time accessor (seed $seed)."
    echo
    echo "| keys/channel | input MB | tool | wall s | peak RSS MB | RSS / input | output MB | wall / gltf-transform |"
    echo "|---:|---:|---|---:|---:|---:|---:|---:|"
} >"$table"

declare -A pace_wall
for keys in $sizes; do
    in=$work/in_${keys}.glb
    "$gen" "$in" "$channels" "$keys" "$seed" >&2
    check_valid "$in"
    in_mb=$(mb "$in")

    echo "timing $keys keys/channel" >&2
    timed "pace_$keys" "$pace" reparam "$in" -o "$work/pace_$keys.glb"
    p_wall=$wall p_rss=$rss
    check_valid "$work/pace_$keys.glb"
    timed "gltf-transform_$keys" "$gt" resample "$in" "$work/gltf-transform_$keys.glb"
    t_wall=$wall t_rss=$rss
    timed "gltfpack_$keys" "$gp" -i "$in" -o "$work/gltfpack_$keys.glb" -af 30
    g_wall=$wall g_rss=$rss
    pace_wall[$keys]=$p_wall

    row() { # tool wall rss output
        awk -v k="$keys" -v f="$in_mb" -v tool="$1" -v w="$2" -v r="$3" -v o="$4" -v tw="$t_wall" 'BEGIN {
            printf "| %d | %s | %s | %.2f | %d | %.2f | %s | %.3f |\n", k, f, tool, w, r, r / f, o, (tw > 0 ? w / tw : 0) }'
    }
    {
        row "gltf-pace reparam" "$p_wall" "$p_rss" "$(mb "$work/pace_$keys.glb")"
        row "gltf-transform resample" "$t_wall" "$t_rss" "$(mb "$work/gltf-transform_$keys.glb")"
        row "gltfpack -af 30" "$g_wall" "$g_rss" "$(mb "$work/gltfpack_$keys.glb")"
    } >>"$table"
done

{
    echo
    echo "gltf-pace wall time per million input keys (translation keys; linear scaling keeps this flat):"
    echo
    for keys in $sizes; do
        awk -v k="$keys" -v c="$channels" -v w="${pace_wall[$keys]}" 'BEGIN {
            printf "- %d keys/channel: %.2f s per 10^6 keys\n", k, w / (k * c / 1e6) }'
    done
    echo
    echo "gltf-pace's own summary (played speed_dev before -> after, the README's measures):"
    echo
    for keys in $sizes; do
        echo "- $keys keys/channel: $(grep -m1 -o 'speed_dev.*' "$work/pace_$keys.log" || echo '(none printed)')"
    done
    echo
    first=${sizes%% *} last=${sizes##* }
    awk -v pw="$p_wall" -v tw="$t_wall" -v pr="$p_rss" -v f="$in_mb" -v k0="$first" -v k1="$last" \
        -v w0="${pace_wall[$first]}" -v w1="${pace_wall[$last]}" 'BEGIN {
        v = (tw > 0 ? pw / tw : 0)
        printf "Targets at %d keys/channel:\n\n", k1
        printf "- wall <= 0.3x gltf-transform resample: %.3fx, %s\n", v, (v <= 0.3 ? "met" : "MISSED")
        printf "- peak RSS <= 2x input file: %.2fx, %s\n", pr / f, (pr / f <= 2 ? "met" : "MISSED")
        if (k1 != k0) {
            q = (w1 / k1) / (w0 / k0)
            printf "- linear in key count: time per key at %d / at %d keys = %.2f (1 = linear), %s\n", k1, k0, q, (q <= 1.25 ? "met" : "MISSED")
        }
    }'
} >>"$table"

# The plots page: 40 channels of the largest size, with and without --html.
last_keys=${sizes##* }
"$gen" "$work/html_in.glb" 40 "$last_keys" "$seed" >&2
timed html_off "$pace" reparam "$work/html_in.glb" -o "$work/html_out.glb"
off_wall=$wall
timed html_on "$pace" reparam "$work/html_in.glb" -o "$work/html_out.glb" --html "$work/plots.html"
{
    echo
    echo "Plots page (--html), 40 channels x $last_keys keys: $(mb "$work/plots.html") MB, wall $off_wall s without it, $wall s with it."
} >>"$table"

# Bounded work: tiny hostile inputs, and one long channel.
hostile() { # OUT.gltf SPAN: one node, 4 LINEAR keys spanning SPAN seconds
    python3 - "$1" "$2" <<'PY'
import base64, json, struct, sys
out, span = sys.argv[1], float(sys.argv[2])
times = [0.0, span / 30, span / 1.5, span]
points = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (2, 1, 0)]
b = b"".join(struct.pack("<f", t) for t in times) + b"".join(struct.pack("<3f", *p) for p in points)
doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"name": "far"}],
       "buffers": [{"byteLength": len(b), "uri": "data:application/octet-stream;base64," + base64.b64encode(b).decode()}],
       "bufferViews": [{"buffer": 0, "byteLength": 16}, {"buffer": 0, "byteOffset": 16, "byteLength": 48}],
       "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "SCALAR", "min": [0], "max": [span]},
                     {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"}],
       "animations": [{"samplers": [{"input": 0, "output": 1}], "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}]}
open(out, "w").write(json.dumps(doc))
PY
}
{
    echo
    echo "Bounded work (one gltf-pace run each, wall time and peak RSS):"
    echo
    echo "| input | outcome | wall s | peak RSS MB |"
    echo "|---|---|---:|---:|"
} >>"$table"
for span in 3e30 3e6; do
    hostile "$work/span_$span.gltf" "$span"
    timed "span_$span" "$pace" reparam "$work/span_$span.gltf" -o "$work/span_$span.glb"
    echo "| 4 keys spanning $span s | $(grep -o -m1 'more than the limit[^;]*' "$work/span_$span.log" || echo 're-timed') | $wall | $rss |" >>"$table"
done
hostile "$work/small.gltf" 3
if "$pace" reparam "$work/small.gltf" -o "$work/small.glb" --samples 100000000 >"$work/samples.log" 2>&1; then
    echo "bench.sh: --samples 1e8 was accepted" >&2
    exit 1
fi
echo "| --samples 100000000 | usage error (exit 2) before any work | - | - |" >>"$table"
"$gen" "$work/long.glb" 1 1000000 "$seed" >&2
timed long "$pace" reparam "$work/long.glb" -o "$work/long_out.glb"
echo "| 1 channel of 10^6 keys ($(mb "$work/long.glb") MB) | re-timed | $wall | $rss |" >>"$table"

# Keys and bytes: the grid and --tolerance against the peers (writes
# $work/keys.md; the README's table with BENCH_README=1)
echo "keys and bytes (scripts/bench_keys.py)" >&2
readme_flag=()
[ "${BENCH_README:-0}" = 1 ] && readme_flag=(--readme "$root/README.md")
python3 "$root/scripts/bench_keys.py" "$work" "${readme_flag[@]}" >/dev/null
{
    echo
    echo "Keys and bytes of the re-timed translation channels (scripts/bench_keys.py):"
    echo
    cat "$work/keys.md"
} >>"$table"

cat "$table"
