#!/usr/bin/env python3
# Test-only: the search over designed maps of specs/ch9-virtual-target.mission ([Z] §9.1,
# engine/tests/virtual_target.rs, MAP_SEARCH). A design is the list of Gaussian threats (name,
# x km, y km, sigma x km, sigma y km, rotation deg) that replaces the spec's map threats; the
# source gives none of them (nor start, goal, cruise speed, fr), while K_e 0.0004, the r_p values
# (0.5 / 2 / 5 km), fmax 0.025 and the algorithms are the source's and are not touched. Each
# design is flown with `sortie run` three times:
#   A  the spec with vt500 / vt2000 / vt5000 each in a one-member rendezvous team at the goal,
#      at the VT's arrival time, proximity 500 m, no re-plan (the VT is the §9.1 one; the team
#      only keeps the UAV flying past r_p: the test's `arrive500`), planner as in the spec;
#   T1 the planner alone with fmax 0.0125, T3 with fmax 0.04 (claim 43).
# From A's samples two measurements per VT flight: to the first sample after the VT's arrival
# within 500 m of the goal (the planner's waypoint radius; to the mission's end if never), and
# the spec's own rule (the first such sample within r_p). Scored on claim 43 (TPS fmax: shorter
# and more exposed), 44 (below 2 km: vt500 shorter and more exposed than vt2000; above: vt5000
# longer and more exposed than vt2000), 45 (the planner shorter and less exposed than every VT
# flight), under both measurements, with no sample in A3 (the spec's no-incursion check) and
# small continuous margins for the hill-climb. Claims 46-47 fly specs/ch9-rendezvous.mission
# (its own map) and are not affected. One JSON line per design on stdout.
#
#   S=/work/bin/sortie TH=2 [AREA='area x ...'] tests/regressions/ch9_map_search.py SEED DESIGN N [SCALE]
# (DESIGN: a JSON list, or previous / hand)
import sys, re, math, json, csv, os, random
from searchlib import flown, pool, spec, trajectory

SPEC = spec("ch9-virtual-target")
GOAL = (12000.0, 12000.0)
START = (-12000.0, -12000.0)
CRUISE = 30.0
T_VT = math.hypot(GOAL[0] - START[0], GOAL[1] - START[1]) / CRUISE
RP = {"vt500": 500.0, "vt2000": 2000.0, "vt5000": 5000.0}
ARRIVE_M = 500.0
# The mission area (a geofence the guard keeps every vehicle inside): designed, not the source's.
AREA = os.environ.get("AREA")  # e.g. "area x -15 km .. 15 km, y -15 km .. 15 km"; default: the spec's


def threats_text(d):
    s = ""
    for (n, x, y, sx, sy, rot) in d:
        s += f"    threat {n} gaussian {{\n      mean ({x} km, {y} km)\n      sigma ({sx} km, {sy} km)\n"
        if rot:
            s += f"      rotation {rot} deg\n"
        s += "    }\n"
    return s


def spec_map(d):
    """The spec with its threats replaced by design d; rules and checks dropped (run only)."""
    a = SPEC.index("    threat ")
    b = SPEC.index("  }\n\n  uav vt500")
    t = SPEC[:a] + threats_text(d) + SPEC[b:]
    t = re.sub(r"\n  (rule|check) [^\n]*", "", t)
    return re.sub(r"\n  area [^\n]*", "\n  " + AREA, t, count=1) if AREA else t


def with_teams(t):
    teams = ""
    for n in RP:
        teams += (f"  team arrive-{n} rendezvous {{\n    members [{n}]\n    at (12 km, 12 km)\n"
                  f"    time {T_VT:.6f} s\n    proximity 500 m\n    replan 24000 s\n  }}\n\n")
    i = t.rindex("}")
    return t[:i] + teams + t[i:]


def planner_only(t, fmax):
    a = t.index("  uav vt500 {")
    b = t.index("  uav planner {")
    t = t[:a] + t[b:]
    return t.replace("fmax 0.025 /km^2", f"fmax {fmax} /km^2")


def run(txt):
    with flown(txt, err_chars=800) as r:
        if r is None:
            return None
        out, o = r
        j = json.loads(out)
        res = {}
        for v in j["vehicles"]:
            n = v["name"]
            rows = list(csv.DictReader(open(o + f"/{n}.csv"))) if os.path.exists(o + f"/{n}.csv") else None
            if rows is None:
                sm = trajectory(o, n)["samples"]
                if isinstance(sm, dict):  # column-wise
                    keys = list(sm.keys())
                    rows = [dict(zip(keys, vals)) for vals in zip(*[sm[k] for k in keys])]
                else:
                    rows = sm
            samp = [(float(r["t_s"]), float(r["x_m"]), float(r["y_m"]), float(r["ptem_per_km2"]))
                    for r in rows]
            res[n] = dict(L=v["length_m"], E=v["exposure"], a3=v.get("samples_in_a3", 0),
                          end=samp[-1][0], s=samp)
        return res


def along(s, stop):
    l = e = 0.0
    for i, (t, x, y, f) in enumerate(s):
        if i:
            p = s[i - 1]
            l += math.hypot(x - p[1], y - p[2])
            e += 0.5 * (f + p[3]) * (t - p[0])
        if stop(t, x, y):
            return t, l, e
    return None, l, e


def margin(lo, hi, scale):
    """Positive when lo < hi, in [-1, 1]."""
    return math.tanh((hi - lo) / scale)


def evaluate(d, ex):
    base = spec_map(d)
    A, T1, T3 = ex.map(run, [with_teams(base), planner_only(base, 0.0125), planner_only(base, 0.04)])
    if A is None or T1 is None or T3 is None:
        return -100, {}
    dg = lambda x, y: math.hypot(x - GOAL[0], y - GOAL[1])
    arr, rpm = {}, {}
    for n, rp in RP.items():
        s = A[n]["s"]
        arr[n] = along(s, lambda t, x, y: t >= T_VT and dg(x, y) <= ARRIVE_M)
        rpm[n] = along(s, lambda t, x, y, rp=rp: t >= T_VT and dg(x, y) <= rp)
    P = A["planner"]
    a3 = sum(v["a3"] for v in A.values()) + T1["planner"]["a3"] + T3["planner"]["a3"]
    fmaxf = max(f for v in A.values() for (_, _, _, f) in v["s"])
    t1, t3 = T1["planner"], T3["planner"]
    c43 = t3["L"] < t1["L"] and t3["E"] > t1["E"]
    sc = 0.0
    ok = {}
    for tag, M, w in (("a", arr, 10), ("r", rpm, 4)):
        a, b, c = M["vt500"], M["vt2000"], M["vt5000"]
        lo = a[1] < b[1] and a[2] > b[2]
        hi = b[1] < c[1] and b[2] < c[2]
        p45 = all(P["L"] < M[n][1] and P["E"] < M[n][2] for n in RP)
        ok[tag + "44lo"], ok[tag + "44hi"], ok[tag + "45"] = lo, hi, p45
        sc += w * (lo + hi + p45)
        sc += 0.3 * w * (margin(a[1], b[1], 500) + margin(b[2], a[2], 1) + margin(b[1], c[1], 500)
                         + margin(b[2], c[2], 1) + sum(margin(P["E"], M[n][2], 1) + margin(P["L"], M[n][1], 500) for n in RP)) / 4
    arrived = [arr[n][0] is not None for n in RP]
    sc += 10 * c43 + 3 * arrived[0] + 3 * arrived[1] + 1 * arrived[2] - 20 * (a3 > 0)
    full = c43 and ok["a44lo"] and ok["a44hi"] and ok["a45"] and a3 == 0 and arrived[0] and arrived[1]
    r = lambda v: None if v is None else round(v, 1)
    info = dict(full=full, c43=c43, a3=a3, fmaxf=round(fmaxf, 4), **ok,
                arr={n: (r(arr[n][0]), round(arr[n][1] / 1e3, 2), round(arr[n][2], 2)) for n in RP},
                rp={n: (r(rpm[n][0]), round(rpm[n][1] / 1e3, 2), round(rpm[n][2], 2)) for n in RP},
                planner=(round(P["L"] / 1e3, 2), round(P["E"], 2), round(P["end"], 1)),
                tps=[(round(t["L"] / 1e3, 2), round(t["E"], 2)) for t in (t1, P, t3)])
    return round(sc, 3), info


def perturb(d, rng, scale):
    out = []
    for (n, x, y, sx, sy, rot) in d:
        out.append((n, round(x + rng.gauss(0, 0.7) * scale, 2), round(y + rng.gauss(0, 0.7) * scale, 2),
                    round(min(4.0, max(0.6, sx * math.exp(rng.gauss(0, 0.1) * scale))), 2),
                    round(min(4.0, max(0.6, sy * math.exp(rng.gauss(0, 0.1) * scale))), 2),
                    round(rot + rng.gauss(0, 5) * scale, 1)))
    return out


# The map before the search (area +-15 km), and the hand design both climbs started from.
PREVIOUS = [("d1", -6, -5.5, 1.2, 1, 0), ("d2", 0, 0.5, 1.5, 1.2, 45), ("d3", 6.5, 6, 1, 1.1, 0),
           ("o1", -8, 6, 2, 2, 0), ("o2", 8, -7, 2, 1.5, 0)]
HAND = [("d1", -6, -5.5, 1.2, 1, 0), ("d2", 0, 0.5, 1.5, 1.2, 45), ("v3", 6.87, 6.87, 1.5, 1.5, 0),
        ("o1", -8, 6, 2, 2, 0), ("o2", 8, -7, 2, 1.5, 0), ("v1", 8.33, 12.32, 1.5, 1.5, 0),
        ("v2", 12.32, 8.33, 1.5, 1.5, 0)]
# The climbs (engine/tests/virtual_target.rs MAP_SEARCH):
#   AREA='area x -15 km .. 15 km, y -15 km .. 15 km' ... ch9_map_search.py 7 hand 400 0.6  (109 flown)
#   ... ch9_map_search.py 11 '<best of the first>' 300 0.5  (area +-20 km, 185 flown; the spec's map:
#   d1, d2, v3 = d3, o1, o2, v1 = g1, v2 = g2)

if __name__ == "__main__":
    rng = random.Random(int(sys.argv[1]))
    named = {"previous": PREVIOUS, "hand": HAND}
    d = named[sys.argv[2]] if sys.argv[2] in named else [tuple(p) for p in json.loads(sys.argv[2])]
    N = int(sys.argv[3])
    SC = float(sys.argv[4]) if len(sys.argv) > 4 else 1.0
    with pool() as ex:
        bs, bi = evaluate(d, ex)
        print(json.dumps(dict(i=0, sc=bs, d=d, **bi)), flush=True)
        for i in range(1, N + 1):
            nd = perturb(d, rng, SC * (0.5 if i % 3 else 1.0))
            sc, info = evaluate(nd, ex)
            print(json.dumps(dict(i=i, sc=sc, d=nd, **info)), flush=True)
            if sc >= bs:
                d, bs = nd, sc
