#!/usr/bin/env python3
"""What stratification can do for a soft shadow at N samples (issue 30's "soft shadow <= 0.125x random").

A point in a penumbra sees the light's square cut by an occluder's edge. The estimate is the visible fraction of N
light samples. This draws edges of random direction and offset through the unit square (kept when 2-98% of it is
visible), and gives the RMSE of jittered sqrt(N) x sqrt(N) stratified samples over that of N independent ones.
Stratified error for an edge falls as N^-3/4 against random's N^-1/2 (Mitchell 1996): at 16 samples about 0.5.

Usage: scripts/stratified_edge_bound.py [N (a square, default 16)] [EDGES (default 300)]
"""
import math
import random
import sys


def ratio(n_side, edges, reps=20, seed=1):
    rng = random.Random(seed)
    se_strat = se_rand = 0.0
    n = n_side * n_side
    kept = 0
    while kept < edges:
        theta, c = rng.uniform(0, 2 * math.pi), rng.uniform(-0.5, 0.5)
        nx, ny = math.cos(theta), math.sin(theta)

        def visible(x, y):
            return 1.0 if (x - 0.5) * nx + (y - 0.5) * ny > c else 0.0

        g = 200  # the visible fraction by a fine grid
        exact = sum(visible((i + 0.5) / g, (j + 0.5) / g) for i in range(g) for j in range(g)) / (g * g)
        if not 0.02 < exact < 0.98:
            continue
        kept += 1
        for _ in range(reps):
            s = sum(visible((i + rng.random()) / n_side, (j + rng.random()) / n_side)
                    for i in range(n_side) for j in range(n_side)) / n
            r = sum(visible(rng.random(), rng.random()) for _ in range(n)) / n
            se_strat += (s - exact) ** 2
            se_rand += (r - exact) ** 2
    return math.sqrt(se_strat / se_rand)


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 16
    edges = int(sys.argv[2]) if len(sys.argv) > 2 else 300
    side = int(round(math.sqrt(n)))
    if side * side != n or n < 1 or edges < 1:
        sys.exit("stratified_edge_bound: N must be a square (4, 16, 64, ...) and EDGES positive")
    print("%d samples: stratified RMSE / random RMSE on an edge through the light = %.3f" % (n, ratio(side, edges)))
