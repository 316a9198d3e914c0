#!/usr/bin/env python3
"""A polygon-heavy NFF scene for benchmarks: a 48 x 48 heightfield of triangles (4,608, like
SPD's `mount` in spirit: many small polygons under a hierarchy) with three mirror spheres and
three lights, 512 x 512.

    python3 scripts/terrain_nff.py > terrain.nff
"""

import math
import random


def main():
    random.seed(3)
    n = 48
    h = [[0.3 * math.sin(3 * (i / n * 2 - 1)) * math.cos(2 * (j / n * 2 - 1)) + 0.05 * random.random()
          for j in range(n + 1)] for i in range(n + 1)]
    out = ["# a terrain of triangles (a heightfield) with three mirror spheres",
           "v", "from 0 -2.6 1.6", "at 0 0 0", "up 0 0 1", "angle 45", "hither 0.01",
           "resolution 512 512", "b 0.1 0.2 0.4", "l 3 -3 4", "l -3 -2 5", "l 0 3 3",
           "f 0.6 0.5 0.4 0.7 0.3 20 0 1"]

    def p(i, j):
        return (i / n * 2 - 1, j / n * 2 - 1, h[i][j])

    for i in range(n):
        for j in range(n):
            a, b, c, d = p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)
            for tri in ((a, b, c), (a, c, d)):
                out.append("p 3")
                out += ["%g %g %g" % v for v in tri]
    out.append("f 0.9 0.9 0.9 0.2 0.6 50 0 1")
    for (x, y, z, r) in [(0, 0, 0.8, 0.35), (-0.6, 0.4, 0.6, 0.2), (0.6, 0.3, 0.5, 0.25)]:
        out.append("s %g %g %g %g" % (x, y, z, r))
    print("\n".join(out))


if __name__ == "__main__":
    main()
