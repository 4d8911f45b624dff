#!/usr/bin/env python3
# Test-only: the search over designed Ch. 7 maps (engine/tests/ch7_cases.rs, MAP_SEARCH). The
# source flies its three cases on one map of 17 Gaussians it does not give (Z-14, "in the 30 km
# x 30 km area of operation, there are 17 threat sources along with the restricted regions"):
# a design is the 17 Gaussians (name, x km, y km, sigma x km, sigma y km, rotation deg), put in
# place of the map block of all three specs/ch7-case*.mission. r4 (the case-3 second stop,
# claim 29's designed element) is not moved. Each design is flown with `sortie run` six times:
# cases 1-3 as specified (both UAVs, `new` gradient search and `old` point search, in one
# mission) and with `minimum-averaging off` (claim 31's ablation). Scored on every Ch. 7 claim
# at once, with the verdict rules of engine/tests/ch7_cases.rs: 23, 27, 28, 29, 30, 32 (the
# gate: the claims reproduced today, which a design must keep) and 24, 25, 26, 31, plus the
# narrative (the case-1 target crosses three restricted regions, case 3 stops first outside
# A3). A hill-climb from the specs' map (or START.json, the 17 Gaussians as a JSON list); one JSON line per
# design on stdout. A perturbation moves 1-3 Gaussians (centre, sigmas, rotation) or puts one
# far from every track (FILLERS) somewhere in the slow case-2 wander. The search of 2026-12-25
# (recorded as MAP_SEARCH in engine/tests/ch7_cases.rs) found the g9 of the specs.
#
#   S=target/release/sortie TH=2 SCALE=1.6 tests/regressions/ch7_map_search.py SEED N [START.json]
import sys, re, math, json, os, random
from searchlib import at_seed, flown, pool, spec, trajectory

SPEC = {c: spec(f"ch7-case{c}") for c in (1, 2, 3)}
MAP = re.compile(r"  map \{\n.*?\n  \}\n", re.S)
GAUSS = re.compile(
    r"threat (\S+) gaussian \{\s*mean \((\S+) km, (\S+) km\)\s*sigma \((\S+) km, (\S+) km\)(?:\s*rotation (\S+) deg)?"
)
FR = 0.025  # /km^2, Table 7.2's fr
AVG_KEY = "      kd towards 10 away 60\n"


def spec_map(txt):
    return [
        (n, float(a), float(b), float(sx), float(sy), float(r or 0))
        for n, a, b, sx, sy, r in GAUSS.findall(MAP.search(txt).group(0))
    ]


def map_text(gs):
    s = "  map {\n    fr 0.025 /km^2\n"
    for n, a, b, sx, sy, r in gs:
        s += f"    threat {n} gaussian {{\n      mean ({a} km, {b} km)\n      sigma ({sx} km, {sy} km)\n"
        if r:
            s += f"      rotation {r} deg\n"
        s += "    }\n"
    return s + "  }\n"


def f_at(gs, x, y):
    """PTEM (Eq. 3.10 with rotation) in /km^2 at (x, y) km."""
    s = 0.0
    for _, a, b, sx, sy, r in gs:
        c, si = math.cos(math.radians(r)), math.sin(math.radians(r))
        dx, dy = x - a, y - b
        u, v = c * dx + si * dy, -si * dx + c * dy
        s += math.exp(-0.5 * (u * u / (sx * sx) + v * v / (sy * sy))) / (2 * math.pi * sx * sy)
    return s


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def fly(txt):
    with flown(txt) as run:
        if run is None:
            return None
        r = dict(summary={v["name"]: v for v in json.loads(run[0])["vehicles"]})
        for e in ("new", "old", "convoy"):
            r[e] = trajectory(run[1], e)
        return r


def metrics(fl, who):
    tg = fl["convoy"]["samples"]
    te = sum(0.5 * (a["ptem_per_km2"] + b["ptem_per_km2"]) * (b["t_s"] - a["t_s"]) for a, b in zip(tg, tg[1:]))
    tl = sum(math.hypot(b["x_m"] - a["x_m"], b["y_m"] - a["y_m"]) for a, b in zip(tg, tg[1:]))
    s = fl["summary"][who]
    return dict(telr=s["exposure"] / te, lr=s["length_m"] / tl, tipr=(s["time_in_proximity_s"] or 0) / s["end_time_s"])


def dists(fl, who, t0, t1):
    return [
        math.hypot(a["x_m"] - b["x_m"], a["y_m"] - b["y_m"])
        for a, b in zip(fl[who]["samples"], fl["convoy"]["samples"])
        if t0 <= a["t_s"] <= t1
    ]


def end_state(fl, who):
    u, t = fl[who]["samples"], fl["convoy"]["samples"]
    te = u[-1]["t_s"]
    err = 0.0
    for a, b in zip(u, t):
        if a["t_s"] >= te - 100 and a.get("target_est_x_m") is not None:
            err = max(err, math.hypot(a["target_est_x_m"] - b["x_m"], a["target_est_y_m"] - b["y_m"]))
    return math.hypot(u[-1]["x_m"] - t[-1]["x_m"], u[-1]["y_m"] - t[-1]["y_m"]), err


def reversals(fl, who, windows):
    d = fl[who]["decisions"]
    n = 0
    for t0, t1 in windows:
        w = [x for x in d if t0 <= x["t_s"] <= t1]
        turns = [wrap(b["heading_cmd_rad"] - a["heading_cmd_rad"]) for a, b in zip(w, w[1:])]
        turns = [a for a in turns if abs(a) > math.radians(0.5)]
        n += sum(1 for a, b in zip(turns, turns[1:]) if a * b < 0)
    return n


def fac(d, k):
    for a, b in d["factors"]:
        if a == k:
            return b
    return None


def local_minima(fl):
    d = fl["new"]["decisions"]
    n = rev = 0
    for k in range(1, len(d) - 1):
        if fac(d[k], "local_min") == "yes":
            n += 1
            a = wrap(d[k]["heading_cmd_rad"] - d[k - 1]["heading_cmd_rad"])
            b = wrap(d[k + 1]["heading_cmd_rad"] - d[k]["heading_cmd_rad"])
            if a * b < 0 and abs(a) > math.radians(0.5) and abs(b) > math.radians(0.5):
                rev += 1
    return n, rev


def feasibility(fl):
    bad = n = 0
    lag = 0.0
    psi_max = math.radians(10) * 3
    for who in ("new", "old"):
        s, d = fl[who]["samples"], fl[who]["decisions"]
        ts = [x["t_s"] for x in s]
        import bisect

        def before(t):
            return s[bisect.bisect_right(ts, t + 1e-9) - 1]

        for k, x in enumerate(d):
            n += 1
            h = before(x["t_s"])["heading_rad"]
            if abs(wrap(x["heading_cmd_rad"] - h)) > psi_max + 1e-6 or not (20 - 1e-9 <= x["speed_cmd_mps"] <= 50 + 1e-9):
                bad += 1
            if k + 1 < len(d):
                lag = max(lag, math.degrees(abs(wrap(before(d[k + 1]["t_s"])["heading_rad"] - x["heading_cmd_rad"]))))
    return bad, n, lag


def work(fl, who):
    w = [5 if fac(x, "F1") is not None else 60 + (5 if fac(x, "look_ahead_clear") is not None else 0) for x in fl[who]["decisions"]]
    return sum(w) / len(w), min(w), max(w)


def a3_episodes(fl):
    n, inside = 0, False
    for s in fl["convoy"]["samples"]:
        a = s["ptem_per_km2"] >= FR
        n += a and not inside
        inside = a
    return n


def evaluate(gs, ex, seed=None, ablation=True):
    """Score and claims of the design `gs`, flown at the specs' seeds or (`seed`) at another
    sensor-noise seed; without `ablation` the averaging-off flights are not flown (claim 31 is
    then judged on the averaging-on flights and means nothing)."""
    mt = map_text(gs)
    jobs = []
    for c in (1, 2, 3):
        t = MAP.sub(lambda _: mt, SPEC[c], count=1)
        if seed is not None:
            t = at_seed(t, seed)
        jobs += [t, t.replace(AVG_KEY, AVG_KEY + "      minimum-averaging off\n")] if ablation else [t]
    res = list(ex.map(fly, jobs))
    if any(r is None for r in res):
        return -1, dict(error=True)
    k = 2 if ablation else 1
    F = {c: res[k * (c - 1)] for c in (1, 2, 3)}
    A = {c: res[k * (c - 1) + k - 1] for c in (1, 2, 3)}
    M = {(c, w): metrics(F[c], w) for c in (1, 2, 3) for w in ("new", "old")}
    # 23: work per update, uniform for the gradient search, varying for the point search
    ok23 = True
    for c in (1, 2, 3):
        n, nlo, nhi = work(F[c], "new")
        o, olo, ohi = work(F[c], "old")
        ok23 &= nlo == nhi and olo < ohi and 5 <= o / n <= 20
    # 24, 25
    T = lambda c, w: M[(c, w)]["telr"]
    r2 = T(2, "new") / T(2, "old")
    s24 = [T(1, "new") < T(1, "old"), T(3, "new") < T(3, "old"), abs(r2 - 1) <= 0.15]
    o1, n1, o2, n2, o3, n3 = (M[(c, w)] for c in (1, 2, 3) for w in ("old", "new"))
    s25 = [o1["lr"] < n1["lr"], o1["tipr"] > n1["tipr"], o2["lr"] < n2["lr"], o2["tipr"] > n2["tipr"], n3["lr"] < o3["lr"], n3["tipr"] > o3["tipr"]]
    # 26
    dn, en = end_state(F[1], "new")
    do, eo = end_state(F[1], "old")
    s26 = [dn < 2000, en < 500, do > 2000]
    # 27
    rv_o, rv_n = reversals(F[2], "old", [(750, 1300), (1500, 1800)]), reversals(F[2], "new", [(750, 1300), (1500, 1800)])
    ok27 = rv_o >= 2 * max(rv_n, 1)
    # 28 (r_p 1 km in case 3)
    share = lambda v: sum(1 for x in v if x <= 1001) / max(len(v), 1)
    in1n, in1o = share(dists(F[3], "new", 660, 800)), share(dists(F[3], "old", 660, 800))
    ok28 = in1n > 0.8 and in1o < in1n
    # 29
    st = F[3]["convoy"]["samples"][-1]
    tx, ty = st["x_m"] / 1e3, st["y_m"] / 1e3
    nn = out = 0
    for i in range(41):
        for j in range(41):
            dx, dy = -1 + 2 * i / 40, -1 + 2 * j / 40
            if math.hypot(dx, dy) <= 1:
                nn += 1
                out += f_at(gs, tx + dx, ty + dy) < FR
    outside = out / nn
    in2n, in2o = share(dists(F[3], "new", 1400, 1600)), share(dists(F[3], "old", 1400, 1600))
    e3n, e3o = end_state(F[3], "new"), end_state(F[3], "old")
    ok29 = 0 < outside < 0.5 and in2n > 0.5 and in2o < 0.5 * in2n and e3n[0] <= 1001 and e3o[0] > 2000 and e3o[1] > 1000
    # 30
    n37 = sum(1 for c in (1, 2, 3) for d in F[c]["new"]["decisions"] if d["state"] in ("state-3", "state-7"))
    nall = sum(len(F[c]["new"]["decisions"]) for c in (1, 2, 3))
    hdc = [float(fac(d, "psi_hdc_deg")) for d in F[3]["new"]["decisions"] if 660 <= d["t_s"] <= 800 and fac(d, "psi_hdc_deg") is not None]
    hdc = sum(hdc) / max(len(hdc), 1)
    ok30 = n37 / nall < 0.05 and hdc > 135
    # 31
    on = [local_minima(F[c]) for c in (1, 2, 3)]
    off = [local_minima(A[c]) for c in (1, 2, 3)]
    son, soff = (sum(x[0] for x in on), sum(x[1] for x in on)), (sum(x[0] for x in off), sum(x[1] for x in off))
    rate = lambda x: x[1] / max(x[0], 1)
    ok31 = son[0] > 0 and rate(soff) > 1.25 * rate(son)
    # The test's rule above compares a few reversals (16 updates with a minimum ahead on the
    # specs' map): half the designs near it pass it or fail it by chance. The search rewards
    # only an oscillation that occurs off and not on: at 6 or more minima ahead, reversals at
    # half of them or more with the averaging off and at a fifth or fewer with it on.
    osc31 = soff[0] >= 6 and rate(soff) >= 0.5 and rate(son) <= 0.2
    # 32
    bad = n = 0
    lag = 0.0
    for c in (1, 2, 3):
        b, k, l = feasibility(F[c])
        bad, n, lag = bad + b, n + k, max(lag, l)
    ok32 = bad == 0 and lag < 3.0
    # narrative: three restricted regions crossed by the case-1 target; case 3's first stop free
    ep1 = a3_episodes(F[1])
    stop1 = F[3]["convoy"]["samples"]
    stop1 = [s for s in stop1 if 660 <= s["t_s"] <= 800]
    free1 = all(s["ptem_per_km2"] < FR for s in stop1)
    gate = ok23 and ok27 and ok28 and ok29 and ok30 and ok32 and ep1 == 3 and free1
    held = dict(osc31=osc31, c23=ok23, c24=all(s24), c25=all(s25), c26=all(s26), c27=ok27, c28=ok28, c29=ok29, c30=ok30, c31=ok31, c32=ok32)
    sc = (100 * gate + 20 * (all(s24) + all(s25) + all(s26) + osc31) + 3 * sum(s24) - 10 * max(0, abs(r2 - 1) - 0.15)
          + 3 * sum(s25) + 3 * sum(s26) - min(dn, 6000) / 2000)
    info = dict(gate=gate, held=held, n_held=sum(v for k, v in held.items() if k.startswith("c")), s24=s24, r2=round(r2, 3), s25=s25, s26=s26,
                table={f"{c}{w[0]}": [round(M[(c, w)][k], 3) for k in ("telr", "lr", "tipr")] for c in (1, 2, 3) for w in ("new", "old")},
                end1=[round(dn), round(en), round(do), round(eo)], rev27=[rv_o, rv_n], in1=[round(in1n, 2), round(in1o, 2)],
                stop2=[round(outside, 3), round(in2n, 2), round(in2o, 2), round(e3n[0]), round(e3o[0]), round(e3o[1])],
                s37=round(n37 / nall, 4), hdc=round(hdc, 1), lm=[son, soff], infeasible=bad, lag=round(lag, 2), ep1=ep1, free1=free1,
                fmax_new=[round(max(s["ptem_per_km2"] for s in F[c]["new"]["samples"]) / FR, 3) for c in (1, 2, 3)])
    return sc, info


# The Gaussians far (> 4.9 km) from every case's target path: moved into the case-2 wander
# (x 1.5..6 km, y -1.5..8.5 km) or elsewhere as designs.
FILLERS = ["g6", "g8", "g9", "g10", "g13", "g14", "g16", "g17"]
FIXED = ["r4"]


def perturb(gs, rng, scale):
    gs = [list(g) for g in gs]
    for _ in range(rng.choice([1, 1, 2, 3])):
        i = rng.randrange(len(gs))
        if gs[i][0] in FIXED:
            continue
        if gs[i][0] in FILLERS and rng.random() < 0.3:
            gs[i][1:] = [round(rng.uniform(1.5, 6.0), 2), round(rng.uniform(-1.5, 8.5), 2), round(rng.uniform(0.5, 1.3), 2), round(rng.uniform(0.5, 1.3), 2), 0.0]
            continue
        g = gs[i]
        g[1] = round(min(14.5, max(-14.5, g[1] + rng.gauss(0, 0.5) * scale)), 2)
        g[2] = round(min(14.5, max(-14.5, g[2] + rng.gauss(0, 0.5) * scale)), 2)
        g[3] = round(min(3.0, max(0.4, g[3] * math.exp(rng.gauss(0, 0.1) * scale))), 2)
        g[4] = round(min(3.0, max(0.4, g[4] * math.exp(rng.gauss(0, 0.1) * scale))), 2)
        g[5] = round(g[5] + rng.gauss(0, 5) * scale, 1) if rng.random() < 0.3 else g[5]
    return [tuple(g) for g in gs]


def hill_climb(score, move):
    """The climb of both Ch. 7 searches, from argv (SEED N [START.json]): `score(gs, ex)` gives
    (score, info), `move(gs, rng, scale)` a perturbed design; a design at least as good as the
    current one replaces it. One JSON line per design flown."""
    rng = random.Random(int(sys.argv[1]))
    N = int(sys.argv[2])
    gs = [tuple(g) for g in json.load(open(sys.argv[3]))] if len(sys.argv) > 3 else spec_map(SPEC[1])
    assert len(gs) == 17
    with pool() as ex:
        bs, bi = score(gs, ex)
        print(json.dumps(dict(i=0, sc=round(bs, 3), gs=gs, **bi)), flush=True)
        for i in range(1, N + 1):
            nd = move(gs, rng, float(os.environ.get("SCALE", "1")) * (0.5 if i % 3 else 1.0))
            if nd == gs:
                continue
            sc, info = score(nd, ex)
            print(json.dumps(dict(i=i, sc=round(sc, 3), gs=nd, **info)), flush=True)
            if sc >= bs:
                gs, bs = nd, sc


if __name__ == "__main__":
    hill_climb(evaluate, perturb)
