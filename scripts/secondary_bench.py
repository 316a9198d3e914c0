#!/usr/bin/env python3
"""Secondary rays in lanes against depth first, side by side: every scene and technique with
`--secondary lanes` and `--secondary scalar`, interleaved round by round, medians of the whole
render and of the secondary phase, the ratio, the rays by kind and the lanes' occupancy.

    cargo build --release -p raytrace
    python3 scripts/secondary_bench.py [--rounds 7] [--scene FILE ...]

Without --scene: the built-in scene and the paper's 50 random spheres (384 x 384, 50%).
Prints a Markdown table (BENCHMARKS.md, "Secondary rays in lanes").
"""

import argparse
import json
import os
import statistics
import subprocess
import tempfile

BIN = os.path.join(os.path.dirname(__file__), "..", "target", "release", "raytrace")


def run(scene, technique, secondary, tmp):
    stats = os.path.join(tmp, "s.json")
    cmd = [BIN, "render"] + ([scene] if scene else []) + [
        "-o", os.path.join(tmp, "x.png"), "--technique", technique,
        "--secondary", secondary, "--stats", stats,
    ]
    subprocess.run(cmd, check=True, capture_output=True)
    with open(stats) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--scene", action="append", default=[])
    ap.add_argument("--techniques", default="homogeneous,heterogeneous,tiled-simd")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        scenes = a.scene
        if not scenes:
            spheres = os.path.join(tmp, "spheres50.csg")
            subprocess.run([BIN, "gen", "spheres", "--count", "50", "--occupancy", "0.5", "-o", spheres],
                           check=True, capture_output=True)
            scenes = [None, spheres]
        techniques = a.techniques.split(",")
        times = {}
        last = {}
        for _ in range(a.rounds):
            for scene in scenes:
                for t in techniques:
                    for sec in ("lanes", "scalar"):
                        j = run(scene, t, sec, tmp)
                        times.setdefault((scene, t, sec), []).append((j["time_total_ms"], j["time_secondary_ms"]))
                        last[(scene, t, sec)] = j
        print("| scene | technique | scalar total (ms) | lanes total (ms) | speed-up | scalar secondary | lanes secondary | speed-up | lanes full |")
        print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
        for scene in scenes:
            for t in techniques:
                med = {sec: [statistics.median(x[i] for x in times[(scene, t, sec)]) for i in (0, 1)]
                       for sec in ("lanes", "scalar")}
                j = last[(scene, t, "lanes")]
                full = j.get("secondary_lane_occupancy")
                name = "built-in" if scene is None else os.path.basename(scene)
                print(f"| {name} | {t} | {med['scalar'][0]:.1f} | {med['lanes'][0]:.1f} | "
                      f"{med['scalar'][0] / med['lanes'][0]:.2f}x | {med['scalar'][1]:.1f} | {med['lanes'][1]:.1f} | "
                      f"{med['scalar'][1] / med['lanes'][1]:.2f}x | "
                      f"{'-' if full is None else f'{100 * full:.1f}%'} |")
        for scene in scenes:
            j = last[(scene, techniques[0], "lanes")]
            name = "built-in" if scene is None else os.path.basename(scene)
            refl = j["rays_secondary"] - j["rays_refraction"]
            print(f"\n{name}: {j['rays_primary']} primary, {j['rays_shadow']} shadow, {refl} reflection, "
                  f"{j['rays_refraction']} refraction rays; lanes {j['isa']} x{j['lanes']}")


if __name__ == "__main__":
    main()
