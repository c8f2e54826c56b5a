#!/usr/bin/env python3
"""The random sweep: re-times random small assets with one or more builds
and tabulates what the reports say, so that a change can be judged on
paths the fixtures lack.

    python3 scripts/sweep.py [--seeds 1,11,23,37] [--count 300]
                             [--args "--emit cubic"] BIN [BIN...]

Inputs come from `cargo run --release --example gen_random_assets` (300
assets a seed, seeds 1, 11, 23 and 37 by default: 1,200 assets); each
build runs `reparam --out-dir ... --report ...` over each seed's folder.
Per build it prints the channels re-timed, left for no improvement and
missing a target (by target), the worst and median speed_dev while
moving and keys_off, and the median ease_err. Needs only Python 3.
"""

import argparse
import json
import os
import shlex
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def generate(work, seeds, count):
    folders = []
    for seed in seeds:
        out = os.path.join(work, f"inputs-{seed}")
        if not os.path.isdir(out):
            subprocess.run(
                ["cargo", "run", "--release", "--quiet", "--example", "gen_random_assets",
                 "--", out, str(count), str(seed)],
                cwd=ROOT, check=True)
        folders.append(out)
    return folders


def run(binary, folders, work, extra):
    channels = []
    for i, folder in enumerate(folders):
        out = os.path.join(work, f"out-{os.getpid()}-{i}")
        report = out + ".json"
        cmd = [binary, "reparam", folder, "--out-dir", out, "--report", report, "-q"]
        cmd += shlex.split(extra)
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode not in (0, 1):
            sys.exit(f"{binary}: exit {r.returncode}: {r.stderr}")
        with open(report) as f:
            rep = json.load(f)
        for file in rep["files"]:
            channels.extend(file.get("channels", []))
    return channels


def summary(channels):
    retimed = [c for c in channels if c["status"] == "retimed"]
    left = [c for c in channels if c.get("reason") == "no_improvement"]
    missing = [c for c in retimed if c.get("missed")]
    def count(word):
        return sum(1 for c in missing if any(word in m for m in c["missed"]))
    def figures(key):
        return sorted(c[key] for c in retimed if c.get(key) is not None)
    speed, off, ease = figures("moving_speed_dev_after"), figures("keys_off"), figures("ease_err")
    def med(v):
        return statistics.median(v) if v else float("nan")
    return {
        "channels": len(channels),
        "re-timed": len(retimed),
        "left for no improvement": len(left),
        "missing a target": len(missing),
        "  speed while moving": count("constant speed"),
        "  keys_off": count("off the played path"),
        "  ease_err": count("follows the ease"),
        "worst speed_dev while moving": max(speed, default=float("nan")),
        "median speed_dev while moving": med(speed),
        "worst keys_off": max(off, default=float("nan")),
        "median keys_off": med(off),
        "median ease_err": med(ease),
    }


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("bins", nargs="+")
    p.add_argument("--seeds", default="1,11,23,37")
    p.add_argument("--count", type=int, default=300)
    p.add_argument("--args", default="", help="extra reparam options")
    p.add_argument("--work", default=os.path.join(ROOT, "target", "sweep"))
    a = p.parse_args()
    os.makedirs(a.work, exist_ok=True)
    folders = generate(a.work, [int(s) for s in a.seeds.split(",")], a.count)
    rows = []
    with tempfile.TemporaryDirectory(dir=a.work) as tmp:
        for b in a.bins:
            rows.append(summary(run(os.path.abspath(b), folders, tmp, a.args)))
    print("| | " + " | ".join(a.bins) + " |")
    print("|---|" + "---:|" * len(a.bins))
    for key in rows[0]:
        cells = []
        for r in rows:
            v = r[key]
            cells.append(f"{v:.2e}" if isinstance(v, float) else str(v))
        print(f"| {key} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
