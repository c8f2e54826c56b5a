#!/usr/bin/env python3
"""Keys and bytes: gltf-pace's grid and --tolerance against the peers.

    python3 scripts/bench_keys.py WORKDIR [--readme README.md]

Inputs: fixtures/dolly.gltf, fixtures/camera_path.gltf, the benchmark file
(examples/gen_bench_asset, 200 channels x 10,000 keys; BENCH_KEYS_BENCH=0
leaves it out) and, when present, every file of ../shared/corpus/real-assets.
Tools: gltf-pace reparam on its 30 fps grid and with --tolerance 1%, 0.1%
and 0.01% of each path's size; gltfpack -af 30 (the native Debian build,
/usr/bin/gltfpack; its column is left out when that is missing);
glTF-Transform resample (bench/node_modules). Every output is a GLB. The
gltf-pace binaries are taken from $CARGO_TARGET_DIR/release when that is
set, else from target/release.

For each input the channels counted are the translation channels that
gltf-pace re-times by default (found by node name in every output); for
each output, their keys, the whole file's bytes and the worst played
speed_dev while moving among them, measured by `gltf-pace inspect --json`
on that output. Writes WORKDIR/keys.md; with --readme, also replaces the
table between the README's "keys-table" markers.
"""
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGET = Path(os.environ.get("CARGO_TARGET_DIR") or ROOT / "target").resolve()
PACE = TARGET / "release" / "gltf-pace"
GEN = TARGET / "release" / "examples" / "gen_bench_asset"
GLTFPACK = Path("/usr/bin/gltfpack")
GT = ROOT / "bench" / "node_modules" / ".bin" / "gltf-transform"
REAL = ROOT.parent / "shared" / "corpus" / "real-assets"
TOLERANCES = ["1%", "0.1%", "0.01%"]


def run(cmd, **kw):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)


def inspect(path):
    """node name -> (keys, moving speed_dev) of each translation channel."""
    r = run([PACE, "inspect", "--json", path])
    if r.returncode != 0:
        return None
    out = {}
    for a in json.loads(r.stdout)["animations"]:
        for c in a["channels"]:
            if c["path"] != "translation":
                continue
            name = c["node_name"] if c["node_name"] is not None else f"#{c['node']}"
            dev = (c.get("speed") or {}).get("moving_speed_dev")
            keys, worst = out.get(name, (0, 0.0))
            # a channel that does not decode has no key count
            out[name] = (keys + (c["keys"] or 0), max(worst, dev or 0.0))
    return out


def size(path):
    return path.stat().st_size


def measure(output, names):
    if not output.exists():
        return None
    seen = inspect(output)
    if seen is None:
        return None
    keys = sum(seen.get(n, (0, 0.0))[0] for n in names)
    dev = max((seen.get(n, (0, 0.0))[1] for n in names), default=0.0)
    return keys, size(output), dev


def tools(inp, work, stem):
    """(label, command, output) for every tool on `inp`."""
    out = lambda tag: work / f"{stem}.{tag}.glb"
    rows = [("gltf-pace default rate (30 fps, raised or lowered)", [PACE, "reparam", inp, "-o", out("grid"), "-q"], out("grid"))]
    for d in TOLERANCES:
        tag = "tol" + d.rstrip("%").replace(".", "_")
        rows.append(
            (f"gltf-pace --tolerance {d}", [PACE, "reparam", inp, "-o", out(tag), "--tolerance", d, "-q"], out(tag))
        )
    if GLTFPACK.exists():
        rows.append(("gltfpack -af 30", [GLTFPACK, "-i", inp, "-o", out("gltfpack"), "-af", "30", "-kn"], out("gltfpack")))
    if GT.exists():
        rows.append(("glTF-Transform resample", [GT, "resample", inp, out("gt")], out("gt")))
    return rows


def retimed_names(inp, work, stem):
    report = work / f"{stem}.report.json"
    r = run([PACE, "reparam", inp, "-o", work / f"{stem}.probe.glb", "-q", "--report", report])
    if r.returncode != 0 or not report.exists():
        return []
    rep = json.loads(report.read_text())
    names = []
    for f in rep["files"]:
        for c in f["channels"]:
            if c["status"] == "retimed":
                names.append(c["node_name"] if c["node_name"] is not None else f"#{c['node']}")
    return names


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    work = Path(args[0]).resolve()
    readme = Path(args[args.index("--readme") + 1]) if "--readme" in args else None
    work.mkdir(parents=True, exist_ok=True)
    inputs = [("dolly", ROOT / "fixtures" / "dolly.gltf"), ("camera fixture", ROOT / "fixtures" / "camera_path.gltf")]
    if os.environ.get("BENCH_KEYS_BENCH", "1") != "0":
        bench = work / "bench_200x10000.glb"
        if not bench.exists():
            run([GEN, bench, 200, 10000, 1], check=True)
        inputs.append(("benchmark 200 x 10,000", bench))
    real = sorted(p for p in REAL.rglob("*") if p.suffix in (".gltf", ".glb")) if REAL.is_dir() else []

    # one row per input (the real corpus summed), one column per output:
    # keys, then bytes, then the worst played speed_dev while moving
    columns = ["input"] + [t[0] for t in tools(Path("x"), work, "x")]
    rows = []

    def measure_input(inp, names):
        seen = inspect(inp) or {}
        keys = sum(seen.get(n, (0, 0.0))[0] for n in names)
        dev = max((seen.get(n, (0, 0.0))[1] for n in names), default=0.0)
        extra = sum(size(p) for p in inp.parent.glob(inp.stem + "*.bin")) if inp.suffix == ".gltf" else 0
        return keys, size(inp) + extra, dev

    def cells(inp, stem):
        """{column: (keys, bytes, dev)} for one input, or None."""
        names = retimed_names(inp, work, stem)
        if not names:
            return None
        out = {"input": measure_input(inp, names)}
        for tool, cmd, path in tools(inp, work, stem):
            r = run(cmd)
            out[tool] = measure(path, names) if r.returncode == 0 else None
        return len(names), out

    def add_row(label, got):
        n, out = got
        rows.append((label, n, out))

    for label, inp in inputs:
        print(f"bench_keys: {label}", file=sys.stderr)
        got = cells(inp, label.split()[0])
        if got:
            add_row(label, got)
    summed, files, channels = {}, 0, 0
    for i, inp in enumerate(real):
        print(f"bench_keys: {inp.relative_to(REAL)}", file=sys.stderr)
        got = cells(inp, f"real{i}")
        # (files that some tool fails on, or whose output cannot be
        # measured, are left out of the sum for every tool alike)
        if not got or any(m is None for m in got[1].values()):
            continue
        files += 1
        channels += got[0]
        for col, m in got[1].items():
            if m is None:
                continue
            k, b, d, n = summed.get(col) or (0, 0, 0.0, 0)
            summed[col] = (k + m[0], b + m[1], max(d, m[2]), n + 1)
    if files:
        rows.append((f"real corpus, {files} files", channels, summed))

    def fmt(m):
        if m is None:
            return "failed"
        cell = f"{m[0]:,} · {m[1] / 1e3:,.1f} kB · {m[2]:.1e}"
        # (a tool that failed on some files of the corpus: over the rest)
        if len(m) > 3 and m[3] < files:
            cell += f" ({m[3]} files)"
        return cell

    lines = [
        "| input (re-timed channels) | " + " | ".join(columns) + " |",
        "|---|" + "---:|" * len(columns),
    ]
    for label, n, out in rows:
        lines.append(f"| {label} ({n}) | " + " | ".join(fmt(out.get(c)) for c in columns) + " |")
    lines.append("")
    lines.append("Each cell: keys · file size · worst speed_dev while moving.")
    table = "\n".join(lines) + "\n"
    (work / "keys.md").write_text(table)
    print(table)
    if readme:
        text = readme.read_text()
        start, end = "<!-- keys-table:start -->", "<!-- keys-table:end -->"
        if start in text and end in text:
            head, rest = text.split(start, 1)
            _, tail = rest.split(end, 1)
            readme.write_text(head + start + "\n" + table + end + tail)


if __name__ == "__main__":
    main()
