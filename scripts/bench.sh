#!/usr/bin/env bash
# Whole-run benchmark: gltf-pace reparam against native gltfpack's 30 Hz
# resampling (-af 30) and glTF-Transform's resample, on the same generated
# GLB at several sizes, plus a batch of small camera files, one long channel
# and a few bounded-work cases.
#
#   bash scripts/bench.sh [WORKDIR]    (default WORKDIR: TARGET/bench-run)
#
# TARGET is cargo's target folder: $CARGO_TARGET_DIR when set (a relative one
# is taken from the current folder), else ROOT/target; the release binaries
# are built there (cargo build --release) and run from TARGET/release.
#
# Environment:
#   BENCH_CHANNELS     nodes per file in the main table (default 200)
#   BENCH_KEYS         keys per channel, one file each (default "2500 5000 10000")
#   BENCH_SEED         generator seed (default 1)
#   BENCH_VALIDATE=0   skips the glTF-Validator checks of the inputs and of
#                      gltf-pace's outputs
#   BENCH_CAMERAS      files in the batch case (default 100)
#   BENCH_RUNS         runs of each timed command; the median wall is kept
#                      (default 3)
#   BENCH_LONG_KEYS    keys of the one-long-channel case (default 1000000)
#   BENCH_KEYS_BENCH=0 leaves the 200 x 10,000 file out of the keys table
#   BENCH_README=1     also rewrites the keys and timing tables in README.md
# A quick smoke run: BENCH_CHANNELS=20 BENCH_KEYS="500 1000" BENCH_CAMERAS=20
#   BENCH_LONG_KEYS=50000 BENCH_KEYS_BENCH=0 BENCH_VALIDATE=0 bash scripts/bench.sh DIR
#
# Each main input is examples/gen_bench_asset: BENCH_CHANNELS nodes with a
# LINEAR translation and a LINEAR rotation channel sharing one time accessor,
# 32 bytes per key and node (200 x 10,000 keys: 64 MB). One more file of a
# quarter of the channels with 4x the largest key count (default 50 x 40,000
# keys, the same total as 200 x 10,000) is timed for gltf-pace alone, for
# the time-per-key scaling. The batch case is BENCH_CAMERAS small .gltf files
# (data-URI buffer, one camera node, one LINEAR translation channel of 12-40
# unevenly spaced keys along a smooth path), written by this script with a
# fixed seed: one gltf-pace run over the folder against a shell loop of one
# gltfpack run per file.
#
# The peer gltfpack is the native Debian build, /usr/bin/gltfpack (package
# gltfpack; installed with apt-get when missing and running as root);
# glTF-Transform comes pinned from bench/package-lock.json. Every tool runs
# under /usr/bin/time -v (CPU time, user + system, and peak resident set
# size); wall time is taken around it with date +%s%N, and each figure is
# that of the median of BENCH_RUNS runs. Prints a markdown
# report, ending with the targets, and writes it to WORKDIR/results.md; the
# raw /usr/bin/time logs and each run's output stay in WORKDIR.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
if [ -n "${CARGO_TARGET_DIR:-}" ]; then
    case $CARGO_TARGET_DIR in
        /*) ;;
        *) CARGO_TARGET_DIR=$PWD/$CARGO_TARGET_DIR ;;
    esac
    export CARGO_TARGET_DIR
    target=$CARGO_TARGET_DIR
else
    target=$root/target
fi
work=${1:-$target/bench-run}
channels=${BENCH_CHANNELS:-200}
sizes=${BENCH_KEYS:-2500 5000 10000}
seed=${BENCH_SEED:-1}
validate=${BENCH_VALIDATE:-1}
cameras=${BENCH_CAMERAS:-100}
bench_runs=${BENCH_RUNS:-3}
case $bench_runs in '' | *[!0-9]* | 0) echo "bench.sh: BENCH_RUNS must be a positive whole number" >&2; exit 2 ;; esac
long_keys=${BENCH_LONG_KEYS:-1000000}
mkdir -p "$work"
work=$(cd "$work" && pwd)

# need PROGRAM PACKAGE: installs the Debian package when PROGRAM is missing
# (as root with apt-get), else fails
need() {
    [ -x "$1" ] && return 0
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        echo "installing $1 (Debian package '$2')" >&2
        apt-get update -qq && apt-get install -y -qq "$2" >/dev/null
    fi
    if [ ! -x "$1" ]; then
        echo "bench.sh: $1 is missing; install it (Debian: apt-get install $2)" >&2
        exit 1
    fi
}
need /usr/bin/time time
need /usr/bin/gltfpack gltfpack
gp=/usr/bin/gltfpack
gp_version=$("$gp" -v 2>&1 | head -n1 | sed 's/^gltfpack //')
gp_deb=$(dpkg-query -W -f='${Version}' gltfpack 2>/dev/null || echo '?')

echo "building release binaries ($target)" >&2
(cd "$root" && cargo build --release --quiet --bin gltf-pace --example gen_bench_asset)
pace=$target/release/gltf-pace
gen=$target/release/examples/gen_bench_asset

echo "installing glTF-Transform (bench/package-lock.json)" >&2
npm ci --prefix "$root/bench" --no-audit --no-fund --loglevel=error >/dev/null
gt=$root/bench/node_modules/.bin/gltf-transform
gt_version=$(node -p "require('$root/bench/node_modules/@gltf-transform/cli/package.json').version")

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

# timed NAME CMD...: runs CMD $bench_runs times under /usr/bin/time -v and
# sets $wall (seconds, from date around it), $cpu (user + system seconds)
# and $rss (peak resident set size, MB of 10^6 bytes) from the run of median
# wall time, whose /usr/bin/time report is kept as $work/NAME.time. When
# $reset is set, it is evaluated before each run (to empty an output folder).
timed() {
    local name=$1 t0 t1 i
    shift
    local -a walls=()
    for ((i = 0; i < bench_runs; i++)); do
        if [ -n "${reset:-}" ]; then eval "$reset"; fi
        t0=$(date +%s%N)
        if ! /usr/bin/time -v -o "$work/$name.$i.time" "$@" >"$work/$name.log" 2>&1; then
            echo "bench.sh: $name failed; see $work/$name.log" >&2
            cat "$work/$name.log" >&2
            exit 1
        fi
        t1=$(date +%s%N)
        walls+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", (b - a) / 1e9 }') $i")
    done
    local median
    median=$(printf '%s\n' "${walls[@]}" | sort -n | sed -n "$(((bench_runs + 1) / 2))p")
    wall=${median% *}
    i=${median#* }
    mv "$work/$name.$i.time" "$work/$name.time"
    rm -f "$work/$name".[0-9]*.time
    cpu=$(awk -F': ' '/User time \(seconds\)|System time \(seconds\)/ { s += $2 } END { printf "%.2f", s }' "$work/$name.time")
    rss=$(awk -F': ' '/Maximum resident set size/ { printf "%.0f", $2 * 1024 / 1e6 }' "$work/$name.time")
}

mb() { awk -v b="$(stat -c %s "$1")" 'BEGIN { printf "%.1f", b / 1e6 }'; }
# ratio A B [FORMAT]: A / B (0 when B is 0)
ratio() { awk -v a="$1" -v b="$2" -v f="${3:-%.3f}" 'BEGIN { printf f, (b > 0 ? a / b : 0) }'; }

table=$work/results.md
{
    echo "Machine: $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')), load average at start $(cut -d" " -f1-3 /proc/loadavg), $(date -u +%Y-%m-%d)."
    echo "gltf-pace $(cd "$root" && git rev-parse --short HEAD 2>/dev/null || echo '?') (default options), gltfpack $gp_version (native, Debian $gp_deb, $gp), @gltf-transform/cli $gt_version, node $(node --version)."
    echo "Input: $channels nodes x K keys, LINEAR translation + LINEAR rotation sharing one time accessor (seed $seed)."
    echo
    echo "| keys/channel | input MB | tool | wall s | CPU s | peak RSS MB | RSS / input | output MB | wall / gltfpack |"
    echo "|---:|---:|---|---:|---:|---:|---:|---:|---:|"
} >"$table"

# row LABEL INPUT_MB TOOL WALL CPU RSS OUTPUT_MB [GLTFPACK_WALL]
row() {
    awk -v k="$1" -v f="$2" -v tool="$3" -v w="$4" -v c="$5" -v r="$6" -v o="$7" -v gw="${8:-}" 'BEGIN {
        printf "| %s | %s | %s | %.3f | %.2f | %d | %.2f | %s | %s |\n", k, f, tool, w, c, r, r / f, o, (gw > 0 ? sprintf("%.3f", w / gw) : "-") }' >>"$table"
}

# per-file gltf-pace measures, by label: keys/channel, channels, wall, CPU
declare -a runs=()
declare -A run_keys run_channels run_wall run_cpu
for keys in $sizes; do
    in=$work/in_${keys}.glb
    "$gen" "$in" "$channels" "$keys" "$seed" >&2
    check_valid "$in"
    in_mb=$(mb "$in")

    echo "timing $keys keys/channel" >&2
    timed "pace_$keys" "$pace" reparam "$in" -o "$work/pace_$keys.glb"
    p_wall=$wall p_cpu=$cpu p_rss=$rss
    check_valid "$work/pace_$keys.glb"
    timed "gltfpack_$keys" "$gp" -i "$in" -o "$work/gltfpack_$keys.glb" -af 30
    g_wall=$wall g_cpu=$cpu g_rss=$rss
    timed "gltf-transform_$keys" "$gt" resample "$in" "$work/gltf-transform_$keys.glb"
    t_wall=$wall t_cpu=$cpu t_rss=$rss

    runs+=("$keys")
    run_keys[$keys]=$keys run_channels[$keys]=$channels run_wall[$keys]=$p_wall run_cpu[$keys]=$p_cpu
    row "$keys" "$in_mb" "gltf-pace reparam" "$p_wall" "$p_cpu" "$p_rss" "$(mb "$work/pace_$keys.glb")" "$g_wall"
    row "$keys" "$in_mb" "gltfpack -af 30" "$g_wall" "$g_cpu" "$g_rss" "$(mb "$work/gltfpack_$keys.glb")" "$g_wall"
    row "$keys" "$in_mb" "gltf-transform resample" "$t_wall" "$t_cpu" "$t_rss" "$(mb "$work/gltf-transform_$keys.glb")" "$g_wall"
done
# the largest size, for the targets
last=${sizes##* }
last_pw=$p_wall last_gw=$g_wall last_rss=$p_rss last_mb=$in_mb

# Scaling: a quarter of the channels with 4x the keys, gltf-pace only
scale_channels=$((channels / 4 > 0 ? channels / 4 : 1))
scale_keys=$((last * 4))
scale=${scale_keys}x$scale_channels
"$gen" "$work/in_$scale.glb" "$scale_channels" "$scale_keys" "$seed" >&2
check_valid "$work/in_$scale.glb"
echo "timing $scale_channels channels x $scale_keys keys" >&2
timed "pace_$scale" "$pace" reparam "$work/in_$scale.glb" -o "$work/pace_$scale.glb"
check_valid "$work/pace_$scale.glb"
runs+=("$scale")
run_keys[$scale]=$scale_keys run_channels[$scale]=$scale_channels run_wall[$scale]=$wall run_cpu[$scale]=$cpu
row "$scale_keys ($scale_channels channels)" "$(mb "$work/in_$scale.glb")" "gltf-pace reparam" "$wall" "$cpu" "$rss" "$(mb "$work/pace_$scale.glb")"

# label KEY: how a run is named in the lists
label() { echo "${run_channels[$1]} x ${run_keys[$1]} keys"; }
{
    echo
    echo "gltf-pace wall time per million input keys (translation keys; linear scaling keeps this flat):"
    echo
    for r in "${runs[@]}"; do
        awk -v l="$(label "$r")" -v k="${run_keys[$r]}" -v c="${run_channels[$r]}" -v w="${run_wall[$r]}" 'BEGIN {
            printf "- %s: %.3f s per 10^6 keys\n", l, w / (k * c / 1e6) }'
    done
    echo
    echo "gltf-pace CPU time (user + system) per channel, and scaled to a 10,000-key channel:"
    echo
    for r in "${runs[@]}"; do
        awk -v l="$(label "$r")" -v k="${run_keys[$r]}" -v c="${run_channels[$r]}" -v s="${run_cpu[$r]}" 'BEGIN {
            ms = s * 1000 / c
            printf "- %s: %.2f ms per channel, %.2f ms per 10,000 keys\n", l, ms, ms * 10000 / k }'
    done
    echo
    echo "gltf-pace's own summary (played speed_dev before -> after, the README's measures):"
    echo
    for r in "${runs[@]}"; do
        echo "- $(label "$r"): $(grep -m1 -o 'speed_dev.*' "$work/pace_$r.log" || echo '(none printed)')"
    done
} >>"$table"

# The plots page: 40 channels of the largest size, with and without --html.
"$gen" "$work/html_in.glb" 40 "$last" "$seed" >&2
timed html_off "$pace" reparam "$work/html_in.glb" -o "$work/html_out.glb"
off_wall=$wall
timed html_on "$pace" reparam "$work/html_in.glb" -o "$work/html_out.glb" --html "$work/plots.html"
{
    echo
    echo "Plots page (--html), 40 channels x $last keys: $(mb "$work/plots.html") MB, wall $off_wall s without it, $wall s with it."
} >>"$table"

# Batch: many camera-sized files, one gltf-pace run against one gltfpack
# run per file.
rm -rf "$work/cameras" "$work/cameras_pace" "$work/cameras_gltfpack"
mkdir -p "$work/cameras" "$work/cameras_pace" "$work/cameras_gltfpack"
python3 - "$work/cameras" "$cameras" "$seed" <<'PY'
import base64, json, math, random, struct, sys
out_dir, count, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
f32 = lambda x: struct.unpack("<f", struct.pack("<f", x))[0]
for i in range(count):
    rng = random.Random(seed * 1_000_003 + i)
    n = rng.randint(12, 40)
    # uneven key times; the points evenly spaced in the path's parameter,
    # so the played speed varies as in a hand-keyed camera move
    times = [0.0]
    for _ in range(n - 1):
        times.append(times[-1] + rng.uniform(0.15, 1.2))
    base = [rng.uniform(-10, 10) for _ in range(3)]
    drift = [rng.uniform(-20, 20) for _ in range(3)]
    waves = [[(rng.uniform(0.5, 4), rng.uniform(0.3, 1.5), rng.uniform(0, 2 * math.pi)) for _ in range(3)] for _ in range(3)]
    points = []
    for j in range(n):
        u = j / (n - 1)
        points.append([base[a] + drift[a] * u + sum(amp * math.sin(2 * math.pi * f * u + p) for amp, f, p in waves[a])
                       for a in range(3)])
    b = b"".join(struct.pack("<f", t) for t in times) + b"".join(struct.pack("<3f", *p) for p in points)
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
           "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 1000}}],
           "nodes": [{"name": f"camera{i:03d}", "camera": 0}],
           "buffers": [{"byteLength": len(b), "uri": "data:application/octet-stream;base64," + base64.b64encode(b).decode()}],
           "bufferViews": [{"buffer": 0, "byteLength": 4 * n}, {"buffer": 0, "byteOffset": 4 * n, "byteLength": 12 * n}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": n, "type": "SCALAR",
                          "min": [f32(times[0])], "max": [f32(times[-1])]},
                         {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"}],
           "animations": [{"name": "path", "samplers": [{"input": 0, "output": 1, "interpolation": "LINEAR"}],
                           "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}]}
    with open(f"{out_dir}/cam_{i:03d}.gltf", "w") as f:
        json.dump(doc, f)
PY
shopt -s nullglob
cams=("$work"/cameras/*.gltf)
shopt -u nullglob
[ "${#cams[@]}" = "$cameras" ] || { echo "bench.sh: wrote ${#cams[@]} camera files, not $cameras" >&2; exit 1; }
check_valid "${cams[@]}"
cam_keys=$(python3 -c '
import json, sys
print(sum(json.load(open(f))["accessors"][0]["count"] for f in sys.argv[1:]))' "${cams[@]}")
echo "timing the batch of $cameras camera files" >&2
reset='rm -rf "$work/cameras_pace"' timed batch_pace "$pace" reparam "$work/cameras" --out-dir "$work/cameras_pace"
b_pw=$wall b_pc=$cpu b_pr=$rss
shopt -s nullglob
cams_out=("$work"/cameras_pace/*.gltf)
shopt -u nullglob
[ "${#cams_out[@]}" = "$cameras" ] || { echo "bench.sh: gltf-pace wrote ${#cams_out[@]} of $cameras camera files" >&2; exit 1; }
check_valid "${cams_out[@]}"
# shellcheck disable=SC2016 # (expanded by the inner bash)
timed batch_gltfpack bash -c 'gp=$1 out=$2; shift 2
    for f in "$@"; do "$gp" -i "$f" -o "$out/$(basename "$f" .gltf).glb" -af 30 || exit 1; done' \
    _ "$gp" "$work/cameras_gltfpack" "${cams[@]}"
b_gw=$wall b_gc=$cpu b_gr=$rss
b_speedup=$(ratio "$b_gw" "$b_pw" "%.2f")
{
    echo
    echo "Batch: $cameras camera files (.gltf, data-URI buffer, one LINEAR translation channel of 12-40 uneven keys; $cam_keys keys in all):"
    echo
    echo "| run | wall s | CPU s | peak RSS MB |"
    echo "|---|---:|---:|---:|"
    echo "| gltf-pace reparam DIR --out-dir OUT (one process) | $b_pw | $b_pc | $b_pr |"
    echo "| gltfpack -i F -o OUT -af 30, a shell loop over the files | $b_gw | $b_gc | $b_gr |"
    echo
    echo "gltfpack loop / gltf-pace wall: ${b_speedup}x."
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
    echo "Bounded work (one gltf-pace run each):"
    echo
    echo "| input | outcome | wall s | CPU s | peak RSS MB |"
    echo "|---|---|---:|---:|---:|"
} >>"$table"
for span in 3e30 3e6; do
    hostile "$work/span_$span.gltf" "$span"
    timed "span_$span" "$pace" reparam "$work/span_$span.gltf" -o "$work/span_$span.glb"
    echo "| 4 keys spanning $span s | $(grep -o -m1 'more than the limit[^;]*' "$work/span_$span.log" || echo 're-timed') | $wall | $cpu | $rss |" >>"$table"
done
hostile "$work/small.gltf" 3
if "$pace" reparam "$work/small.gltf" -o "$work/small.glb" --samples 100000000 >"$work/samples.log" 2>&1; then
    echo "bench.sh: --samples 1e8 was accepted" >&2
    exit 1
fi
echo "| --samples 100000000 | usage error (exit 2) before any work | - | - | - |" >>"$table"
"$gen" "$work/long.glb" 1 "$long_keys" "$seed" >&2
echo "timing 1 channel of $long_keys keys" >&2
timed long "$pace" reparam "$work/long.glb" -o "$work/long_out.glb"
l_wall=$wall l_cpu=$cpu l_rss=$rss
# the translation channel's f32 data: 4 bytes of time and 12 of value a key
l_data=$(awk -v k="$long_keys" 'BEGIN { printf "%.1f", k * 16 / 1e6 }')
l_ratio=$(ratio "$l_rss" "$l_data" "%.2f")
{
    echo "| 1 channel of $long_keys keys ($(mb "$work/long.glb") MB) | re-timed | $l_wall | $l_cpu | $l_rss |"
    echo
    echo "The long channel: peak RSS $l_rss MB = ${l_ratio}x its translation data ($long_keys keys x 16 bytes of f32 time + value = $l_data MB); $(awk -v s="$l_cpu" -v k="$long_keys" 'BEGIN { printf "%.2f ms CPU per 10,000 keys", s * 1000 * 10000 / k }'); $(grep -m1 -o 'speed_dev.*' "$work/long.log" || echo '(no summary printed)')."
} >>"$table"

# Keys and bytes: the grid and --tolerance against the peers (writes
# $work/keys.md; the README's table with BENCH_README=1). The main table's
# 200 x 10,000 file is the keys table's benchmark file when it was made here.
echo "keys and bytes (scripts/bench_keys.py)" >&2
if [ "$channels" = 200 ] && [ "$seed" = 1 ] && [ -f "$work/in_10000.glb" ]; then
    ln -f "$work/in_10000.glb" "$work/bench_200x10000.glb" 2>/dev/null ||
        cp "$work/in_10000.glb" "$work/bench_200x10000.glb"
fi
readme_flag=()
[ "${BENCH_README:-0}" = 1 ] && readme_flag=(--readme "$root/README.md")
python3 "$root/scripts/bench_keys.py" "$work" "${readme_flag[@]}" >/dev/null
{
    echo
    echo "Keys and bytes of the re-timed translation channels (scripts/bench_keys.py):"
    echo
    cat "$work/keys.md"
} >>"$table"

# Targets
verdict() { if [ "$1" = 1 ]; then echo met; else echo MISSED; fi; }
le() { awk -v a="$1" -v b="$2" 'BEGIN { print (a <= b ? 1 : 0) }'; }
v_wall=$(ratio "$last_pw" "$last_gw")
v_rss=$(ratio "$last_rss" "$last_mb" "%.2f")
per_mkey=()
cpu_10k=()
for r in "${runs[@]}"; do
    per_mkey+=("$(awk -v k="${run_keys[$r]}" -v c="${run_channels[$r]}" -v w="${run_wall[$r]}" 'BEGIN { printf "%.6f", w / (k * c / 1e6) }')")
    cpu_10k+=("$(awk -v k="${run_keys[$r]}" -v c="${run_channels[$r]}" -v s="${run_cpu[$r]}" 'BEGIN { printf "%.4f", s * 1000 / c * 10000 / k }')")
done
spread=$(printf '%s\n' "${per_mkey[@]}" | awk 'NR == 1 || $1 < lo { lo = $1 } NR == 1 || $1 > hi { hi = $1 } END { printf "%.3f", (lo > 0 ? hi / lo - 1 : 0) }')
worst_cpu=$(printf '%s\n' "${cpu_10k[@]}" | sort -g | tail -n1)
if [ "$(le "$v_wall" 0.5)" = 1 ]; then wall_verdict="met, stretch too"
elif [ "$(le "$v_wall" 1)" = 1 ]; then wall_verdict="met (stretch 0.5x missed)"
else wall_verdict=MISSED; fi
{
    echo
    echo "Targets:"
    echo
    echo "- wall <= 1.0x native gltfpack -af 30 at $channels x $last keys (stretch 0.5x): ${v_wall}x, $wall_verdict"
    echo "- peak RSS <= 0.5x the input file at $channels x $last keys: ${v_rss}x, $(verdict "$(le "$v_rss" 0.5)")"
    echo "- wall per 10^6 keys within 15 % over the ${#runs[@]} files above (max / min - 1): $spread, $(verdict "$(le "$spread" 0.15)")"
    echo "- CPU <= 5 ms per 10,000-key channel: worst $(printf '%.2f' "$worst_cpu") ms over the ${#runs[@]} files, $(verdict "$(le "$worst_cpu" 5)")"
    echo "- batch of $cameras camera files >= 5x faster than a gltfpack loop: ${b_speedup}x, $(verdict "$(le 5 "$b_speedup")")"
    echo "- 1 channel of $long_keys keys: peak RSS <= 8x its f32 data ($(awk -v d="$l_data" 'BEGIN { printf "%g", d * 8 }') MB): ${l_ratio}x, $(verdict "$(le "$l_ratio" 8)")"
} >>"$table"

# The README's timing table (BENCH_README=1 writes it between the
# timing-table markers): the largest file, the batch and the long channel.
readme_table=$work/readme_timing.md
{
    echo "| input | gltf-pace wall s | CPU s | peak MB | gltfpack -af 30 wall s | peak MB | glTF-Transform wall s | peak MB |"
    echo "|---|---:|---:|---:|---:|---:|---:|---:|"
    echo "| $channels x $last keys ($last_mb MB) | $last_pw | $p_cpu | $last_rss | $last_gw | $g_rss | $t_wall | $t_rss |"
    echo "| $cameras camera files | $b_pw | $b_pc | $b_pr | $b_gw (a loop) | $b_gr | - | - |"
    echo "| 1 channel of $long_keys keys | $l_wall | $l_cpu | $l_rss | - | - | - | - |"
} >"$readme_table"
if [ "${BENCH_README:-0}" = 1 ]; then
    python3 - "$root/README.md" "$readme_table" "$(date -u +%Y-%m-%d)" "$(cd "$root" && git rev-parse --short HEAD 2>/dev/null || echo '?')" <<'PY'
import sys
readme, table, day, rev = sys.argv[1:]
text = open(readme).read()
start, end = "<!-- timing-table:start -->", "<!-- timing-table:end -->"
if start not in text or end not in text:
    sys.exit("bench.sh: README.md has no timing-table markers")
head, rest = text.split(start, 1)
_, tail = rest.split(end, 1)
body = open(table).read()
note = f"\n(scripts/bench.sh at {rev}, {day}; wall and peak resident memory.)\n"
open(readme, "w").write(head + start + "\n" + body + note + end + tail)
PY
fi

cat "$table"
