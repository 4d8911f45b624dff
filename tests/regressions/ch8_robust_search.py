#!/usr/bin/env python3
# Test-only: the Ch. 8 map search scored over sensor-noise seeds (engine/tests/coop.rs,
# ROBUST_SEARCH). The first search (ch8_map_search.py) scored each design at the spec's seed
# (8) only, and claims 34, 35 and 37, which it made hold there, held at 3 of 10 other seeds
# (coop.rs `verdicts_over_noise_seeds_measured`): the search had selected the noise
# realization along with the design. Here a design is flown at the spec's seed and at SEEDS
# (default 101-106, disjoint from the test's judging seeds 11-20, so that the search does not
# select the realizations it is judged on) with the same map; alpha is derived once per
# design by the spec's rule, from the side-by-side flight at the spec's seed. Per seed,
# coop.rs's rules of claims 33, 34, 35, 37 and 39 (ch8_map_search.py's `ok`). In stages, so
# that a poor design costs few flights: the non-cooperative pair at every seed (claim 35), then
# K_tc 0 (claim 37), then the other cooperative flights (34, 33, 39). A claim counts as robust
# when it holds at the spec's seed and at two thirds or more of SEEDS. The gate: 33 and 39
# robust, and every flight at every seed clean (no member sample in A3, r_ca kept); geometry
# and the three crossings as in ch8_map_search.py. Scored on the gate, the robust count of 34,
# 35 and 37, their counts over all seeds, then continuous margins (centred minus side-by-side;
# the smallest step of the K_tc sweep; 2 r_ca minus the mean distance to the target's path at
# K_tc 0). The spec's seed is scored as one more seed, not a gate: the two chains that first
# gated on ch8_map_search.py's admissibility there (12 and 39 designs, ROBUST_SEARCH) never held
# 37 at more than 1 of 6. One JSON line per design; perturbations are ch8_map_search.py's, on
# the Gaussians near the track only.
#
#   S=target/release/sortie TH=2 tests/regressions/ch8_robust_search.py SEED N [START.json]
import json, math, os, random, sys
import ch8_map_search as m
from searchlib import at_seed, pool

SEEDS = [int(x) for x in os.environ.get("SEEDS", "101,102,103,104,105,106").split(",")]
NEED = math.ceil(2 * len(SEEDS) / 3)
OWN = 8  # the spec's seed (specs/ch8-coop.mission)


def robust_eval(d, ex):
    if not m.geometry_ok(d):
        return -3000, dict(stage="geometry")
    tot = m.tot
    seeds = [OWN] + SEEDS
    # Stage 1: the non-cooperative pair at every seed (claim 35); alpha from the spec's seed's
    # side-by-side flight by the spec's rule.
    jobs = []
    for s in seeds:
        jobs += [at_seed(m.spec_with(d, "centred", 0.5, 3.1e-12), s),
                 at_seed(m.spec_with(d, "side-by-side", 0.5, 3.1e-12), s)]
    nc = list(ex.map(m.run, jobs))
    if any(v is None for v in nc):
        return -3000, dict(stage="noncoop did not fly")
    cen, side = nc[0::2], nc[1::2]
    alpha = m.alpha_of(side[0])
    if side[0]["crossings"] != 3:
        return -2500, dict(stage="crossings", crossings=side[0]["crossings"])
    c35 = [tot(c) > tot(s) for c, s in zip(cen, side)]
    m35 = sum(min(tot(c) - tot(s), 0.1) for c, s in zip(cen, side)) / len(seeds)
    info = dict(alpha=alpha, c35=c35, m35=round(m35, 4),
                nc=[[round(tot(c), 3), round(tot(s), 3)] for c, s in zip(cen, side)])
    base = 10 * sum(c35) + 20 * m35
    if sum(c35) < NEED - 2:
        return base, dict(stage="35", **info)
    # Stage 2: claim 37 (K_tc 0) at every seed.
    k0 = list(ex.map(m.run, [at_seed(m.spec_with(d, "cooperative", 0.0, alpha), s) for s in seeds]))
    if any(v is None for v in k0):
        return -3000, dict(stage="k0 did not fly")
    c37 = [m.holds_37(o) for o in k0]
    m37 = sum(min(2 * m.R_CA - max(o["track"]), 200) for o in k0) / len(seeds) / 1000
    info.update(c37=c37, m37=round(m37, 3), track=[[round(t) for t in o["track"]] for o in k0])
    base += 10 * sum(c37) + 10 * m37
    if sum(c37) + sum(c35) < 2 * NEED - 2:
        return base, dict(stage="37", **info)
    # Stage 3: the other cooperative flights (34, and 33, 39 kept).
    rest = [1, 2, 3, 4, 5]
    jobs = [at_seed(m.spec_with(d, "cooperative", m.K_TC[i], alpha), s) for s in seeds for i in rest]
    got = list(ex.map(m.run, jobs))
    if any(v is None for v in got):
        return -3000, dict(stage="coop did not fly")
    c33, c34, c39, steps, clean = [], [], [], [], []
    for j, s in enumerate(seeds):
        co = [k0[j]] + got[j * len(rest):(j + 1) * len(rest)]
        T = [tot(o) for o in co]
        c33.append(all(t < 1 for t in T + [tot(cen[j]), tot(side[j])]))
        c34.append(m.falls(T))
        c39.append(m.holds_39(co[3]))
        steps.append(min(T[i] - T[i + 1] for i in range(5)))
        clean.append(sum(o["a3"] for o in co + [cen[j], side[j]]) == 0 and all(o["min_sep"] >= m.R_CA for o in co))
    m34 = sum(math.tanh(50 * x) for x in steps) / len(seeds)
    held = {33: c33, 34: c34, 35: c35, 37: c37, 39: c39}
    counts = {c: sum(v[1:]) for c, v in held.items()}
    # Robust: at the spec's seed and at two thirds or more of SEEDS (coop.rs judges at half or
    # more of its own seeds 11-20).
    robust = {c: v[0] and counts[c] >= NEED for c, v in held.items()}
    gate = robust[33] and robust[39] and all(clean)
    score = (200 + 100 * gate + 50 * sum(robust[c] for c in (34, 35, 37))
             + 5 * sum(sum(held[c]) for c in (34, 35, 37)) + 10 * m34 + 20 * m35 + 10 * m37)
    info.update(stage="all", gate=gate, counts=counts, own=[c for c in held if held[c][0]],
                robust=[c for c in robust if robust[c]], clean=sum(clean), m34=round(m34, 3),
                steps=[round(x, 3) for x in steps])
    return score, info


if __name__ == "__main__":
    rng = random.Random(int(sys.argv[1]))
    N = int(sys.argv[2])
    d = json.load(open(sys.argv[3])) if len(sys.argv) > 3 else m.design_of(m.COOP)
    with pool() as ex:
        bs, bi = robust_eval(d, ex)
        print(json.dumps(dict(i=0, sc=round(bs, 3), d=d, **bi)), flush=True)
        for i in range(1, N + 1):
            # Only the Gaussians near the track: a far one leaves every flight as it was.
            nd = m.perturb(d, rng, float(os.environ.get("SCALE", "1")) * (0.5 if i % 3 else 1.0), 1.0)
            sc, info = robust_eval(nd, ex)
            print(json.dumps(dict(i=i, sc=round(sc, 3), d=nd, **info)), flush=True)
            if sc >= bs:
                d, bs = nd, sc
