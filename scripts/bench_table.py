#!/usr/bin/env python3
"""Prints the lanes benchmarks' medians and ratios as a Markdown table.

Reads criterion's results under target/criterion (run `cargo bench -p multic --bench lanes`
first). For each group the ratio column is the variant's speed relative to the group's
reference (`scalar`, or `memcpy` for the data-movement groups, or `wide_naive_lanes` for sums),
and `vs wide` compares a multic or `dsl` (kernel language) variant to the hand-written `wide`
loop of the same group.
"""
import json
import pathlib
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "target/criterion")
REFERENCE = {"shift_1024x1024": "memcpy", "stencil5_1024x1024": "memcpy", "sum_1M": "wide_naive_lanes"}
WIDE = {"sum_1M": "wide_naive_lanes"}


def median_ns(bench_dir):
    est = json.loads((bench_dir / "new" / "estimates.json").read_text())
    return est["median"]["point_estimate"]


def fmt(ns):
    if ns >= 1e6:
        return f"{ns / 1e6:.2f} ms"
    return f"{ns / 1e3:.1f} µs"


groups = sorted(p for p in root.iterdir() if p.is_dir() and p.name != "report")
print("| group | variant | median | speed vs reference | vs wide |")
print("|---|---|---:|---:|---:|")
for g in groups:
    benches = {}
    for b in sorted(g.iterdir()):
        if (b / "new" / "estimates.json").exists():
            benches[b.name] = median_ns(b)
        else:  # parameterised benches: one level deeper
            for p in sorted(b.iterdir()):
                if (p / "new" / "estimates.json").exists():
                    benches[f"{b.name}/{p.name}"] = median_ns(p)
    if not benches:
        continue
    ref_name = REFERENCE.get(g.name, "scalar")
    ref = benches.get(ref_name)
    if ref is None:
        ref_name, ref = next(iter(benches.items()))
    wide = benches.get(WIDE.get(g.name, "wide"))
    for name, ns in benches.items():
        ratio = f"{ref / ns:.2f}x" if name != ref_name else "1 (ref)"
        vs_wide = f"{wide / ns:.2f}x" if wide and name.startswith(("multic", "dsl")) else ""
        print(f"| {g.name} | {name} | {fmt(ns)} | {ratio} | {vs_wide} |")
