#!/usr/bin/env python3
# Test-only: the g3 designs of engine/tests/ch6.rs G3_DESIGN, each flown with ch6_map_search.py's
# evaluation (TE=9: the five cases, Tables 6.1-6.3, r_p 10 km, psi* pi/3) at the specs' seeds
# and at the noise seeds 101..100+N (disjoint from the test's judging seeds 1-20), with g1a-g1c
# the specs'. Prints each flight's flags and, per design, at how many runs each claim held.
# G3_DESIGN's numbers were measured with the g1a-g1c of TE_SEARCH, before ROBUST_SEARCH moved
# them: on today's specs the same command measures today's map.
#
#   S=target/release/sortie TH=2 tests/regressions/ch6_g3_seeds.py '[[x, y, sx, sy, rot], ...]' N
import sys, re, json, os
os.environ.setdefault("TE", "9")
sys.path.insert(0, '/work/main/tests/regressions')
import ch6_map_search as m
from searchlib import at_seed
ORIG = dict(m.SPEC)
G = re.compile(r"threat (g1a|g1b|g1c|g3) gaussian \{\s*mean \((\S+) km, (\S+) km\)\s*sigma \((\S+) km, (\S+) km\)(?:\s*rotation (\S+) deg)?")
pts = {n: (float(a), float(b), float(sx), float(sy), float(r or 0)) for n, a, b, sx, sy, r in G.findall(ORIG[1])}
base = [pts["g1a"], pts["g1b"], pts["g1c"], pts["g3"]]
g3s = json.loads(sys.argv[1])
seeds = [None] + list(range(101, 101 + int(sys.argv[2])))
with m.pool() as ex:
    for g3 in g3s:
        design = base[:3] + [tuple(g3)]
        tally = {}
        for s in seeds:
            for c in ORIG:
                m.SPEC[c] = ORIG[c] if s is None else at_seed(ORIG[c], s)
            sc, i = m.evaluate(design, ex)
            for k in ("ok13", "ok14", "ok15", "ok16", "ok17", "ok19", "ok20b", "ok35", "ok4"):
                tally[k] = tally.get(k, 0) + bool(i.get(k))
            tally["ok22"] = tally.get("ok22", 0) + all(i.get("ok22", [False]))
            tally["s61"] = tally.get("s61", 0) + (i.get("s61") == 8)
            tally["s62"] = tally.get("s62", 0) + (i.get("s62") == 5)
            print(g3, s, "ok15", i.get("ok15"), "ok16", i.get("ok16"), i.get("s15"), "13", i.get("ok13"), "22", i.get("ok22"), "17", i.get("ok17"), flush=True)
        print("TALLY", g3, tally, flush=True)
