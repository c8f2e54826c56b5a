#!/usr/bin/env bash
# Checks that two builds write the same bytes: every output asset and
# every --report file, on the fixtures, small benchmark files, random
# assets of every shape (both emit modes, three eases) and, when present,
# the real-asset corpus in ../shared.
#
#   bash scripts/same_outputs.sh BASE [HEAD]     (git revisions; HEAD: the work tree)
#
# Environment: SAME_RANDOM (random assets, default 300), SAME_WORK
# (default target/same-outputs). Prints the differing files and exits 1
# when any differs.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
base=${1:?usage: same_outputs.sh BASE [HEAD]}
head=${2:-}
count=${SAME_RANDOM:-300}
work=${SAME_WORK:-$root/target/same-outputs}
rm -rf "$work"
mkdir -p "$work/inputs"

# build_at REV DIR: a release binary of REV (the work tree when REV is
# empty) in DIR/gltf-pace
build_at() {
    local rev=$1 dir=$2 src
    mkdir -p "$dir"
    if [ -z "$rev" ]; then
        src=$root
    else
        src=$work/src-$(git -C "$root" rev-parse --short "$rev")
        git -C "$root" worktree add --force --detach "$src" "$rev" >/dev/null
    fi
    echo "building $([ -n "$rev" ] && echo "$rev" || echo 'the work tree')" >&2
    (cd "$src" && CARGO_TARGET_DIR=$root/target/same-build cargo build --release --quiet --bin gltf-pace)
    cp "$root/target/same-build/release/gltf-pace" "$dir/gltf-pace"
    if [ -n "$rev" ]; then
        git -C "$root" worktree remove --force "$src"
    fi
}
build_at "$base" "$work/base"
build_at "$head" "$work/head"

echo "making inputs" >&2
(cd "$root" && cargo run --release --quiet --example gen_random_assets -- "$work/inputs/random" "$count" 7)
(cd "$root" && cargo run --release --quiet --example gen_bench_asset -- "$work/inputs/bench_40x2500.glb" 40 2500 3 >/dev/null)
mkdir -p "$work/inputs/fixtures"
cp "$root"/fixtures/*.gltf "$root"/fixtures/*.bin "$root"/fixtures/*.glb "$root"/fixtures/*.png "$work/inputs/fixtures/"
real=$root/../shared/corpus/real-assets
if [ -d "$real" ]; then
    cp -r "$real" "$work/inputs/real"
else
    echo "note: $real not found; the real-asset corpus is not compared" >&2
fi

configs=(
    "default:"
    "cubic:--emit cubic"
    "ease-in-out:--ease ease-in-out --fps 60"
    "ease-in-out-circ:--ease ease-in-out-circ --fps 60 --emit cubic"
    "sine-ramps:--ease sine-ramps:0.2,0.7 --samples 50"
)

# run BUILD: every input under every configuration, outputs and reports
# under $work/out-BUILD with the same relative paths for both builds
run() {
    local build=$1
    local out=$work/out-$build
    mkdir -p "$out"
    (cd "$work/inputs" && find . -type f \( -name '*.gltf' -o -name '*.glb' \) | sort) | while read -r f; do
        f=${f#./}
        for c in "${configs[@]}"; do
            name=${c%%:*} flags=${c#*:}
            mkdir -p "$out/$name/$(dirname "$f")"
            # relative output and report paths, so the reports of both
            # builds name the same files
            # shellcheck disable=SC2086
            (cd "$out/$name" && "$work/$build/gltf-pace" reparam "$work/inputs/$f" -o "$f" \
                --report "$f.json" -q $flags >/dev/null 2>"$f.stderr" || echo "exit $?" >>"$f.stderr")
        done
    done
}
echo "running both builds" >&2
run base
run head

# the reports name the output by its path: the same relative path in both
differ=0
while read -r f; do
    if ! cmp -s "$work/out-base/$f" "$work/out-head/$f"; then
        echo "differs: $f"
        differ=$((differ + 1))
    fi
done < <(cd "$work/out-base" && find . -type f ! -name '*.stderr' | sort)
total=$(cd "$work/out-base" && find . -type f ! -name '*.stderr' | wc -l)
only_head=$(comm -13 <(cd "$work/out-base" && find . -type f | sort) <(cd "$work/out-head" && find . -type f | sort) | wc -l)
echo "$total files compared, $differ differ, $only_head only in the new build"
[ "$differ" -eq 0 ] && [ "$only_head" -eq 0 ]
