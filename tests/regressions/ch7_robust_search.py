#!/usr/bin/env python3
# Test-only: the Ch. 7 map search scored over sensor-noise seeds (engine/tests/ch7_cases.rs,
# MAP_SEARCH). The first search (ch7_map_search.py) scored each design at the specs' seeds
# only, and several claims it made hold were that noise realization's (they hold at 3 of 10
# other seeds: ch7_cases.rs `verdicts_over_noise_seeds_measured`). Here a design is flown at
# the specs' seeds and at SEEDS (default 101-106, disjoint from the test's judging seeds 1-10,
# so that the search does not select the realizations it is judged on), with the claim rules
# of ch7_map_search.py `evaluate`. A claim counts as robust when it holds at the specs' seeds
# and at two thirds or more of SEEDS. The gate: the claims robust today (23, 28, 30, 32) stay
# robust and the narrative holds (three restricted regions crossed in case 1, case 3's first
# stop free). Scored on the robustness of 27 (the old heading's oscillation), 29 (the loiter
# outside A_r) and 24 (Table 7.3's TELR). Perturbations are ch7_map_search.py's; with R4=1
# the designed r4 (claim 29's stop region) may move and reshape too. GATE and TARGETS (claim
# keys, comma-separated) replace the gate's and the scored claims; SEEDS the search seeds.
# One JSON line per design.
#
#   S=target/release/sortie TH=2 tests/regressions/ch7_robust_search.py SEED N [START.json]
#
# ROBUST_SEARCH's climb (R4=1, seed 1, N 400) started from MAP_SEARCH's map, the specs' before
# it (r2 at (0.5, 1.5) km, sigma (1.2, 1.0); g9 at (5.71, 7.15) km, sigma (0.94, 0.74)); without
# START.json the climb starts from today's specs.
import os, math
import ch7_map_search as m

SEEDS = [int(x) for x in os.environ.get("SEEDS", "101,102,103,104,105,106").split(",")]
GATE = os.environ.get("GATE", "c23,c28,c30,c32").split(",")
TARGETS = os.environ.get("TARGETS", "c27,c29,c24").split(",")


def robust_eval(gs, ex):
    sc0, own = m.evaluate(gs, ex, None, ablation=False)
    if own.get("error"):
        return -1, dict(error=True)
    per = []
    for s in SEEDS:
        sc, info = m.evaluate(gs, ex, s, ablation=False)
        if info.get("error"):
            return -1, dict(error=True)
        per.append(info)
    need = math.ceil(2 * len(SEEDS) / 3)
    count = {c: sum(p["held"][c] for p in per) for c in GATE + TARGETS}
    robust = {c: bool(own["held"][c]) and count[c] >= need for c in GATE + TARGETS}
    gate = all(robust[c] for c in GATE) and own["ep1"] == 3 and own["free1"]
    # continuous margins, averaged over the seeds: claim 27's reversal ratio, claim 29's share
    # within r_p at the second stop (new) and its end distance, claim 24's case-2 ratio
    allp = [own] + per
    m27 = sum(min(p["rev27"][0] / (2 * max(p["rev27"][1], 1)), 1.5) for p in allp) / len(allp)
    m29 = sum(p["stop2"][1] for p in allp) / len(allp)
    m29e = sum(min(p["stop2"][3], 4000) for p in allp) / len(allp)
    m24 = sum(min(abs(p["r2"] - 1), 1) for p in allp) / len(allp)
    score = (100 * gate + sum(30 * robust[c] + 3 * count[c] + 3 * own["held"][c] for c in TARGETS)
             + 5 * m27 + 5 * m29 - m29e / 1000 - 5 * m24)
    info = dict(gate=gate, robust=robust, count=count, own={k: bool(v) for k, v in own["held"].items()},
                m27=round(m27, 3), m29=round(m29, 3), m29e=round(m29e), m24=round(m24, 3),
                stop2=own["stop2"], rev27=[p["rev27"] for p in allp], r2=[p["r2"] for p in allp])
    return score, info


def perturb(gs, rng, scale):
    if os.environ.get("R4") == "1" and rng.random() < 0.25:
        gs = [list(g) for g in gs]
        i = [g[0] for g in gs].index("r4")
        g = gs[i]
        g[1] = round(g[1] + rng.gauss(0, 0.2) * scale, 2)
        g[2] = round(g[2] + rng.gauss(0, 0.2) * scale, 2)
        g[3] = round(min(3.0, max(0.3, g[3] * math.exp(rng.gauss(0, 0.08) * scale))), 2)
        g[4] = round(min(3.0, max(0.3, g[4] * math.exp(rng.gauss(0, 0.08) * scale))), 2)
        return [tuple(g) for g in gs]
    return m.perturb(gs, rng, scale)


if __name__ == "__main__":
    m.hill_climb(robust_eval, perturb)
