#!/usr/bin/env python3
# Test-only: the search over the designed elements of the Ch. 4 scenario (specs/ch4-tps.mission,
# engine/tests/CH4_SCENARIO.md; recorded as ALT_SEARCH in engine/tests/ch4.rs). The source
# ([Z] §4.2) gives the vehicle, the thresholds, threat A's start (-3, -29.5) km and direction
# (+y) and threat B's position and sigma schedule; it does not give threat A's speed and sigma,
# the start, the waypoints or the static threats (Z-5). A design is
#   VA   threat A's speed, m/s (+y)
#   SA   threat A's sigma as a multiple of (1.9, 1.8) km
#   TH   direction of the first leg's start seen from the crossing point C, deg from +x
#        (0: the vehicle comes from the east flying west, as the spec; -30: from the south-east)
#   YC   y of C, the first leg's crossing of A's track x = -3 km, km
#   TC   the time a 50 m/s vehicle reaches C, s (the start is 50 m/s * TC from C along TH)
#   D1   distance from C to W1 along the leg, km
#   R2,P2  W2 = B + R2 (cos P2, sin P2), km, deg
# Everything the source gives, and the static threats, stay as in the spec; W3 stays (15, 35) km.
# Each design is one `sortie run` of the three-vehicle spec, scored on claims 5-9 with the
# criteria of ch4.rs's fidelity rows (claim 10 is a property of the engine, not of the map):
#   5  TPS < SCH < SIM, TPS/SCH within 15 % of 0.79, SIM/SCH within 15 % of 1.77
#   6  the first 1 m parting of the three in 1250-1550 s
#   7  TPS's first reaction (speed change or turn) at least one update before SCH's first turn,
#      TPS's first speed change no later than its first turn, TPS's peak 1300-1800 s in
#      55-66 m/s (+10..+32 %), SCH's widest offset from leg 1 larger than TPS's, SIM in A2
#      during 1300-1800 s
#   8  TPS at Vmin >= 100 s in 1800-2200 s, TPS's peak after 2200 s >= 45 m/s, SCH in A2
#      100-300 s after 2000 s
#   9  end TPS < SIM < SCH, lengths within 5 %
# One JSON line per design on stdout.
#
#   S=/work/bin/sortie TH=2 tests/regressions/ch4_search.py grid|climb SEED N ['DESIGN-JSON']
import sys, re, math, json, csv, random
from searchlib import flown, pool, spec

SPEC = spec("ch4-tps")
# The design of 2026-12-24 (before this search), and the spec's since (the search's best).
PREV = dict(VA=7.2, SA=1.0, TH=0.0, YC=-14.0, TC=1460.0, D1=17.0, R2=5.5, P2=90.0)
BASE = dict(VA=7.5, SA=0.94, TH=-7.86, YC=-13.48, TC=1460.46, D1=24.52, R2=8.0, P2=27.73)


def geometry(d):
    th = math.radians(d["TH"])
    u = (math.cos(th), math.sin(th))  # from C towards the start
    c = (-3.0, d["YC"])
    start = (c[0] + 0.05 * d["TC"] * u[0], c[1] + 0.05 * d["TC"] * u[1])
    w1 = (c[0] - d["D1"] * u[0], c[1] - d["D1"] * u[1])
    p2 = math.radians(d["P2"])
    w2 = (-20.0 + d["R2"] * math.cos(p2), d["R2"] * math.sin(p2))
    heading = (d["TH"] + 180.0) % 360.0
    return start, heading, w1, w2


def spec_of(d):
    start, hd, w1, w2 = geometry(d)
    if not (-60 < start[0] < 80 and -60 < start[1] < 60):
        return None
    t = SPEC
    f = lambda v: f"{v:.3f}".rstrip("0").rstrip(".")
    # Threat A's sigma and velocity, the three starts and the first two waypoints of each
    # vehicle, whatever the spec holds now (a design replaces them all).
    t, n = re.subn(r"(threat a gaussian \{\n\s+mean \(-3 km, -29.5 km\)\n)\s+sigma \([^)]*\)\n\s+velocity \([^)]*\)",
                   lambda m: m.group(1) + f"      sigma ({f(1.9*d['SA'])} km, {f(1.8*d['SA'])} km)\n      velocity (0 m/s, {f(d['VA'])} m/s)", t)
    assert n == 1
    t, n = re.subn(r"start \([^)]*\) heading \S+ deg", f"start ({f(start[0])} km, {f(start[1])} km) heading {f(hd)} deg", t)
    assert n == 3
    t, n = re.subn(r"waypoints \[\n\s+\([^)]*\) within 1 km,\n\s+\([^)]*\) within 1 km,",
                   f"waypoints [\n        ({f(w1[0])} km, {f(w1[1])} km) within 1 km,\n        ({f(w2[0])} km, {f(w2[1])} km) within 1 km,", t)
    assert n == 3
    # The spec's goldens and checks are not this design's.
    t = re.sub(r"  check golden .*\n", "", t)
    return t


def flight(txt):
    with flown(txt, "csv") as run:
        if run is None:
            return None
        o = run[1]
        r = {}
        for n in ("tps", "sch", "sim"):
            rows = list(csv.DictReader(open(f"{o}/{n}.csv")))
            r[n] = [(float(x["t_s"]), float(x["x_m"]), float(x["y_m"]), float(x["heading_rad"]),
                     float(x["speed_mps"]), float(x["ptem_per_km2"]), x["region"]) for x in rows]
        return r


def measure(s, leg_hd, w1):
    dt = [s[i + 1][0] - s[i][0] if i + 1 < len(s) else 0.0 for i in range(len(s))]
    m = dict(first_turn=None, first_dv=None, peak_a=0.0, off1=0.0, vmin_b=0.0, peak_after=0.0,
             a2_2000=0.0, a2_a=0.0, exp=0.0)
    nx, ny = -math.sin(math.radians(leg_hd)), math.cos(math.radians(leg_hd))
    x0, y0 = s[0][1], s[0][2]
    leg1 = True
    for i, (t, x, y, h, v, f, reg) in enumerate(s):
        m["exp"] += f * dt[i]
        dh = abs((math.degrees(h) - leg_hd + 180.0) % 360.0 - 180.0)
        if m["first_turn"] is None and dh > 1.0:
            m["first_turn"] = t
        if m["first_dv"] is None and abs(v - 50.0) > 1e-6:
            m["first_dv"] = t
        if 1300 <= t <= 1800:
            m["peak_a"] = max(m["peak_a"], v)
            if reg == "A2":
                m["a2_a"] += dt[i]
        if leg1:
            m["off1"] = max(m["off1"], abs((x - x0) * nx + (y - y0) * ny))
            if math.hypot(x - w1[0] * 1e3, y - w1[1] * 1e3) <= 1000:
                leg1 = False
        if 1800 <= t <= 2200 and abs(v - 39.0) < 1e-6:
            m["vmin_b"] += dt[i]
        if t > 2200:
            m["peak_after"] = max(m["peak_after"], v)
        if t >= 2000 and reg == "A2":
            m["a2_2000"] += dt[i]
    m["end"] = s[-1][0]
    m["len"] = sum(math.hypot(s[i + 1][1] - s[i][1], s[i + 1][2] - s[i][2]) for i in range(len(s) - 1)) / 1e3
    return m


def split(r):
    for a, b, c in zip(r["tps"], r["sch"], r["sim"]):
        if math.hypot(a[1] - b[1], a[2] - b[2]) > 1 or math.hypot(a[1] - c[1], a[2] - c[2]) > 1:
            return a[0]
    return math.inf


def score(d):
    txt = spec_of(d)
    if txt is None:
        return -1, {}
    r = flight(txt)
    if r is None:
        return -1, {}
    start, hd, w1, w2 = geometry(d)
    t, c, i = (measure(r[n], hd, w1) for n in ("tps", "sch", "sim"))
    sp = split(r)
    r1, r2 = t["exp"] / c["exp"], i["exp"] / c["exp"]
    ok5 = t["exp"] < c["exp"] < i["exp"] and abs(r1 / 0.79 - 1) <= 0.15 and abs(r2 / 1.77 - 1) <= 0.15
    ok6 = 1250 <= sp <= 1550
    react = min(x for x in (t["first_dv"], t["first_turn"], math.inf) if x is not None)
    sturn = c["first_turn"] if c["first_turn"] is not None else math.inf
    k7 = [react + 3.0 <= sturn,
          t["first_dv"] is not None and (t["first_turn"] is None or t["first_dv"] <= t["first_turn"]),
          55.0 <= t["peak_a"] <= 66.0,
          c["off1"] > t["off1"],
          i["a2_a"] > 0]
    k8 = [t["vmin_b"] >= 100, t["peak_after"] >= 45.0, 100 <= c["a2_2000"] <= 300]
    lens = [t["len"], c["len"], i["len"]]
    ok9 = t["end"] < i["end"] < c["end"] and max(lens) / min(lens) - 1 < 0.05
    ok7, ok8 = all(k7), all(k8)
    # Continuous part: closeness of the ratios, of the peak to 60 m/s, of SCH's A2 time to 200 s.
    cont = -abs(math.log(max(r1, 1e-9) / 0.79)) - abs(math.log(max(r2, 1e-9) / 1.77)) \
        - abs(t["peak_a"] - 60.0) / 40.0 - abs(c["a2_2000"] - 200.0) / 400.0
    sc = 10 * (ok5 + ok6 + ok7 + ok8 + ok9) + 2 * (sum(k7) + sum(k8)) + 6 * ok6 + 6 * ok9 + cont
    info = dict(ok5=ok5, ok6=ok6, ok7=ok7, ok8=ok8, ok9=ok9, k7=k7, k8=k8, split=sp,
                exp=[round(t["exp"], 4), round(c["exp"], 4), round(i["exp"], 4)],
                ratios=[round(r1, 3), round(r2, 3)], end=[t["end"], c["end"], i["end"]],
                len=[round(x, 2) for x in lens], tps_dv=t["first_dv"], tps_turn=t["first_turn"],
                sch_turn=c["first_turn"], peak_a=round(t["peak_a"], 1), vmin_b=round(t["vmin_b"]),
                peak_after=round(t["peak_after"], 1), sch_a2_2000=round(c["a2_2000"]),
                off1=[round(t["off1"] / 1e3, 2), round(c["off1"] / 1e3, 2)])
    return sc, info


STEP = dict(VA=2.0, SA=0.15, TH=12.0, YC=3.0, TC=40.0, D1=4.0, R2=0.7, P2=15.0)
LIM = dict(VA=(1.0, 40.0), SA=(0.5, 2.0), TH=(-80.0, 80.0), YC=(-25.0, -2.0), TC=(1300.0, 1500.0),
           D1=(3.0, 30.0), R2=(3.5, 8.0), P2=(0.0, 180.0))


def perturb(d, rng, k):
    n = dict(d)
    for key in rng.sample(sorted(STEP), k):
        lo, hi = LIM[key]
        n[key] = round(min(hi, max(lo, d[key] + rng.gauss(0, 1) * STEP[key])), 2)
    return n


def rand_design(rng):
    return {k: round(rng.uniform(*LIM[k]), 2) for k in LIM}


if __name__ == "__main__":
    mode, seed, N = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    rng = random.Random(seed)
    d0 = dict(BASE, **(json.loads(sys.argv[4]) if len(sys.argv) > 4 else {}))
    with pool() as ex:
        if mode == "grid":
            ds = [d0] + [rand_design(rng) for _ in range(N)]
            for j, (dd, (sc, info)) in enumerate(zip(ds, ex.map(score, ds))):
                print(json.dumps(dict(i=j, sc=round(sc, 3), d=dd, **info)), flush=True)
        else:
            bs, bi = score(d0)
            print(json.dumps(dict(i=0, sc=round(bs, 3), d=d0, **bi)), flush=True)
            best = d0
            for j in range(1, N + 1, 2):
                cands = [perturb(best, rng, 1 + (j // 2) % 3) for _ in range(2)]
                for dd, (sc, info) in zip(cands, ex.map(score, cands)):
                    print(json.dumps(dict(i=j, sc=round(sc, 3), d=dd, **info)), flush=True)
                    if sc >= bs:
                        best, bs = dd, sc
