#!/usr/bin/env python3
"""Two builds of the `raytrace` binary side by side: the same renders, interleaved.

    python3 scripts/compare_builds.py OLD_BINARY NEW_BINARY [--rounds N] [--scene FILE ...]

Each round renders every scene with every technique once with each binary, in alternating
order (old first in even rounds, new first in odd ones), so that a busy spell of a shared machine
hits both alike. Prints, per scene and technique, the median wall time of each binary (from the
`--stats` JSON, `time_total_ms`), their ratio, and whether the two wrote the same PNG, ids and
depth bytes. Without `--scene`, the built-in scene at its own size.
"""

import argparse
import hashlib
import json
import os
import statistics
import subprocess
import sys
import tempfile

TECHNIQUES = ["homogeneous", "heterogeneous", "tiled-simd", "reference"]


def render(binary, scene, technique, out_dir, tag):
    """One render; returns (time_total_ms, digest of the PNG, ids and depth files)."""
    base = os.path.join(out_dir, tag)
    args = [binary, "render"] + ([scene] if scene else []) + [
        "--technique", technique, "-o", base + ".png", "--stats", base + ".json",
        "--ids", base + ".ids.npy", "--depth", base + ".depth.npy",
    ]
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL)
    with open(base + ".json") as f:
        ms = json.load(f)["time_total_ms"]
    h = hashlib.sha256()
    for ext in (".png", ".ids.npy", ".depth.npy"):
        with open(base + ext, "rb") as f:
            h.update(f.read())
    return ms, h.hexdigest()


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("old")
    p.add_argument("new")
    p.add_argument("--rounds", type=int, default=9)
    p.add_argument("--scene", action="append", default=[])
    a = p.parse_args()
    if a.rounds < 1:
        sys.exit("--rounds must be at least 1")
    scenes = a.scene or [""]
    times = {}
    digests = {}
    with tempfile.TemporaryDirectory() as d:
        for r in range(a.rounds):
            for s in scenes:
                for t in TECHNIQUES:
                    order = [("old", a.old), ("new", a.new)]
                    if r % 2:
                        order.reverse()
                    for name, binary in order:
                        ms, dg = render(binary, s, t, d, f"{name}-{t}")
                        times.setdefault((s, t, name), []).append(ms)
                        digests.setdefault((s, t, name), set()).add(dg)
            print(f"round {r + 1} / {a.rounds}", file=sys.stderr)
    print("| scene | technique | old (ms) | new (ms) | new / old | same outputs |")
    print("|---|---|---:|---:|---:|---|")
    for s in scenes:
        for t in TECHNIQUES:
            old = statistics.median(times[(s, t, "old")])
            new = statistics.median(times[(s, t, "new")])
            same = digests[(s, t, "old")] == digests[(s, t, "new")] and len(digests[(s, t, "old")]) == 1
            print(f"| {s or 'built-in'} | {t} | {old:.1f} | {new:.1f} | {new / old:.3f} | {'yes' if same else 'NO'} |")


if __name__ == "__main__":
    main()
