#!/usr/bin/env python3
# Test-only: the Ch. 6 case-1 region (g1a-g1c) searched with every design scored over noise
# seeds (engine/tests/ch6.rs, ROBUST_SEARCH). The searches of TE_SEARCH scored each design at
# the specs' seeds only; across noise seeds case 1 is lost for good at some of them (the loss
# of claim 13 is then never regained), which breaks Tables 6.1 and 6.2 there. Here a design is
# flown with ch6_map_search.py's evaluation (TE=9: the five cases, Tables 6.1-6.3 at the
# source's columns, r_p 10 km, psi* pi/3) at the specs' seeds and at SEEDS (default 101-106,
# disjoint from the test's judging seeds 1-20); g3 stays the specs' (G3_DESIGN). A claim is
# robust when it holds at the specs' seeds and at two thirds or more of SEEDS. Gate: 14, 16,
# 17, 19 and 22 robust. Scored on the robustness of Tables 6.1 (18) and 6.2 (20) and on claim
# 13. A hill-climb over g1a-g1c from the specs' design; one JSON line per design.
#
#   S=target/release/sortie TH=2 tests/regressions/ch6_robust_search.py SEED N
#
# ROBUST_SEARCH's climb (seed 1, N 300) started from TE_SEARCH's g1a-g1c, the specs' before it
# ((13.61, -16.12) km, sigma (4.97, 2.3), -0.7 deg; (8.11, -8.94), (3.76, 3.62), 1.5 deg;
# (12.25, -11.34), (4.15, 6.03), 47.1 deg); today's specs hold its result.
import sys, re, os, json, math, random
os.environ.setdefault("TE", "9")
import ch6_map_search as m
from searchlib import at_seed

ORIG = dict(m.SPEC)
SEEDS = [int(x) for x in os.environ.get("SEEDS", "101,102,103,104,105,106").split(",")]
G = re.compile(r"threat (g1a|g1b|g1c|g3) gaussian \{\s*mean \((\S+) km, (\S+) km\)\s*sigma \((\S+) km, (\S+) km\)(?:\s*rotation (\S+) deg)?")
START = {n: (float(a), float(b), float(sx), float(sy), float(r or 0)) for n, a, b, sx, sy, r in G.findall(ORIG[1])}
KEYS = ["ok13", "ok14", "ok16", "ok17", "ok19", "ok22", "t61", "t62"]


def flags(i):
    return dict(ok13=bool(i.get("ok13")), ok14=bool(i.get("ok14")), ok16=bool(i.get("ok16")),
                ok17=bool(i.get("ok17")), ok19=bool(i.get("ok19")), ok22=all(i.get("ok22", [False])),
                t61=i.get("s61") == 8, t62=i.get("s62") == 5 and bool(i.get("ok20b")))


def robust_eval(pts, ex):
    per = []
    for s in [None] + SEEDS:
        for c in ORIG:
            m.SPEC[c] = ORIG[c] if s is None else at_seed(ORIG[c], s)
        sc, i = m.evaluate(pts, ex)
        if sc < 0:
            return -1, dict(error=True)
        per.append(flags(i))
    need = math.ceil(2 * len(SEEDS) / 3)
    count = {k: sum(p[k] for p in per[1:]) for k in KEYS}
    robust = {k: per[0][k] and count[k] >= need for k in KEYS}
    gate = all(robust[k] for k in ("ok14", "ok16", "ok17", "ok19", "ok22"))
    score = 100 * gate + sum(30 * robust[k] + 3 * count[k] + 3 * per[0][k] for k in ("t61", "t62", "ok13"))
    return score, dict(gate=gate, robust=robust, count=count, own=per[0])


def perturb(pts, rng, scale):
    return m.perturb(pts[:-1], rng, scale) + [pts[-1]]


if __name__ == "__main__":
    rng = random.Random(int(sys.argv[1]))
    N = int(sys.argv[2])
    pts = [START["g1a"], START["g1b"], START["g1c"], START["g3"]]
    with m.pool() as ex:
        bs, bi = robust_eval(pts, ex)
        print(json.dumps(dict(i=0, sc=bs, pts=pts, **bi)), flush=True)
        for k in range(1, N + 1):
            nd = perturb(pts, rng, float(os.environ.get("SCALE", "1")) * (0.5 if k % 3 else 1.0))
            sc, info = robust_eval(nd, ex)
            print(json.dumps(dict(i=k, sc=sc, pts=nd, **info)), flush=True)
            if sc >= bs:
                pts, bs = nd, sc
