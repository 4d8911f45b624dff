#!/usr/bin/env python3
# Test-only: the search over the designed map of the [Z] Ch. 8 tracking specs (engine/tests/coop.rs,
# MAP_SEARCH). A design is the 19 Gaussians (name, x km, y km, sigma x km, sigma y km, rotation
# deg) that replace the map of specs/ch8-coop.mission and specs/ch8-noncoop.mission (they share
# it). Only designed elements change: starts, speeds, sensors, K_e, K_tc, link, r_ca and the
# target law stay the source's. alpha, designed by a rule (header of ch8-coop: the mean f_min
# over the mean d_min of the fixed-disk side-by-side flight), is re-derived on each design from
# that flight (2 significant figures) before the cooperative flights are flown.
#
# Each design is flown with `sortie run --format json --out` exactly as coop.rs flies the Plan:
# centred and side-by-side (non-cooperative, K_tc 0.5), then cooperative K_tc 0, 0.25, 0.4, 0.5,
# 0.7, 1 (`SUBSET=1` adds K_tc 0.5 with `pdf subset off`, claim 42's ablation, reported only:
# claim 42's verdict needs the engine's per-update replay, which only coop.rs can do). It is
# scored on every Ch. 8 claim the map can move, with coop.rs's criteria:
#   33 every total TELR < 1; 34 the cooperative total strictly falls at every K_tc step;
#   35 centred > side-by-side; 36 every K_tc > 0.3 below both non-cooperative totals;
#   37 K_tc 0: final radii 5 m, both within 2 r_ca of the target's path on average over
#      [300 s, end], r_ca kept; 38 both members have the target in their own sensor range in the
#      last 100 s of every cooperative flight, exactly one in each non-cooperative one (coop.rs
#      `keeps`), and the same with relayed measurements counted ("38r": the other member has it
#      in its own range and the pair is within the 4 km link, coop.rs `keeps_relayed`);
#   39 K_tc 0.5: a radius goes above 1.1 km and back, each above it on < 50 % of its updates;
#   40 K_tc 0.5 shorter and less exposed (pair totals) than both non-cooperative cases.
# A design is admissible only if 33, 34, 35, 37, 39 (reproduced today; 41 flies its own map) hold, no
# member of any flight has a sample in A3, every cooperative flight keeps r_ca on the samples,
# the target crosses exactly three restricted regions (the source's narrative, §8.2.2) and every
# Gaussian's larger sigma is >= 1.2 km (3-sigma circle >= 3.6 km, larger than the largest disk's
# 3.4 km reach: the premise §8.1.3 narrates). A hill-climb from a start design; one JSON line per
# design on stdout.
#
#   S=/work/bin/sortie TH=2 tests/regressions/ch8_map_search.py SEED N [START.json]
import sys, re, math, json, os, random
from searchlib import flown, pool, spec, trajectory

COOP = spec("ch8-coop")
NAMES = ["hawk", "kite"]
SENSOR = [2000.0, 1500.0]
LINK = 4000.0
R_INIT, R_MIN, R_CA, LOST_S = 1100.0, 5.0, 250.0, 100.0
K_TC = [0.0, 0.25, 0.4, 0.5, 0.7, 1.0]
SIG_MIN = 1.2  # km: 3 sigma >= 3.6 km > 2 x 1.7 km - 5 m
AREA = (-24.0, 12.0, -18.0, 15.0)
NEAR = {"r1", "r2", "r3", "r4", "r5", "r6", "r7", "g8", "g17"}
BLK = re.compile(r"(?:    //[^\n]*\n)*    threat (\w+) gaussian \{\n(.*?)\n    \}\n", re.S)


def design_of(txt):
    out = []
    for m in BLK.finditer(txt):
        body = m.group(2)
        mean = re.search(r"mean \((\S+) km, (\S+) km\)", body)
        sig = re.search(r"sigma \((\S+) km, (\S+) km\)", body)
        rot = re.search(r"rotation (\S+) deg", body)
        out.append([m.group(1), float(mean.group(1)), float(mean.group(2)),
                    float(sig.group(1)), float(sig.group(2)), float(rot.group(1)) if rot else 0.0])
    return out


def map_text(d):
    s = ""
    for n, x, y, sx, sy, rot in d:
        s += f"    threat {n} gaussian {{\n      mean ({x:g} km, {y:g} km)\n      sigma ({sx:g} km, {sy:g} km)\n"
        if rot:
            s += f"      rotation {rot:g} deg\n"
        s += "    }\n"
    return s


def spec_with(d, mode, ktc, alpha, subset=True):
    t = COOP
    first = BLK.search(t).start()
    t = BLK.sub("", t)
    t = t[:first] + map_text(d) + t[first:]
    assert t.count("gaussian {") == 19
    t = t.replace("    mode cooperative\n", f"    mode {mode}\n")
    t = re.sub(r"    ktc \S+", f"    ktc {ktc:g}", t)
    t = re.sub(r"    alpha \S+", f"    alpha {alpha:.2g}", t)
    if not subset:
        t = t.replace("    pdf subset on", "    pdf subset off")
    # The checks are coop.rs's measures here, not the spec's expectations.
    t = re.sub(r"  check golden [^\n]*\n", "", t)
    t = re.sub(r"  expect [^\n]*\n", "", t)
    return t


def run(txt):
    with flown(txt, err_chars=800) as r:
        if r is None:
            return None
        j = json.loads(r[0])
        tr = {n: trajectory(r[1], n) for n in NAMES + ["convoy"]}
    return measure(j, tr)


def measure(j, tr):
    tg = tr["convoy"]["samples"]
    o = dict(telr=[0, 0], len=[0, 0], a3=0, keeps=[False, False], last=[None, None], final_r=[0, 0],
             max_r=[0, 0], above=[0, 0], grown_back=[False, False], track=[0, 0], fmin=[], dmin=[])
    t_end = tg[-1]["t_s"]
    for k, n in enumerate(NAMES):
        v = next(v for v in j["vehicles"] if v["name"] == n)
        o["telr"][k] = v["exposure"] / v["target_exposure"]
        o["len"][k] = v["length_m"]
        o["a3"] += v["samples_in_a3"]
        s = tr[n]["samples"]
        for a, b in zip(s, tg):
            if math.hypot(a["x_m"] - b["x_m"], a["y_m"] - b["y_m"]) <= SENSOR[k]:
                o["last"][k] = a["t_s"]
        o["keeps"][k] = o["last"][k] is not None and o["last"][k] >= t_end - LOST_S
        # Closest approach to the target over the last LOST_S (shaping of claim 38's score).
        o.setdefault("end_d", [0, 0])[k] = min(math.hypot(a["x_m"] - b["x_m"], a["y_m"] - b["y_m"])
                                               for a, b in zip(s, tg) if a["t_s"] >= t_end - LOST_S)
        radii, fm, dm = [], [], []
        for dec in tr[n]["decisions"]:
            f = dict(dec["factors"])
            if "r_p_m" in f:
                radii.append(float(f["r_p_m"].split(",")[k]))
            if "f_min_per_km2" in f:
                fm.append(float(f["f_min_per_km2"].split(",")[k]))
                dm.append(float(f["d_min_m"].split(",")[k]))
        o["fmin"] += fm
        o["dmin"] += dm
        o["final_r"][k] = radii[-1]
        o["max_r"][k] = max(radii)
        o["above"][k] = sum(r > R_INIT + 1e-6 for r in radii) / len(radii)
        fa = next((i for i, r in enumerate(radii) if r > R_INIT + 1e-6), None)
        o["grown_back"][k] = fa is not None and any(r <= R_INIT for r in radii[fa:])
    # Mean distance to the target's path flown so far, over [300 s, end] (claim 37).
    px = [b["x_m"] for b in tg]
    py = [b["y_m"] for b in tg]
    for k, n in enumerate(NAMES):
        tot, cnt = 0.0, 0
        for i, a in enumerate(tr[n]["samples"]):
            if a["t_s"] < 300.0:
                continue
            best = math.inf
            ax, ay = a["x_m"], a["y_m"]
            for q in range(i):
                vx, vy = px[q + 1] - px[q], py[q + 1] - py[q]
                vv = vx * vx + vy * vy
                u = min(1.0, max(0.0, ((ax - px[q]) * vx + (ay - py[q]) * vy) / vv)) if vv > 0 else 0.0
                dd = math.hypot(ax - px[q] - u * vx, ay - py[q] - u * vy)
                if dd < best:
                    best = dd
            tot += best
            cnt += 1
        o["track"][k] = tot / cnt
    h, c = tr["hawk"]["samples"], tr["kite"]["samples"]
    o["min_sep"] = min(math.hypot(a["x_m"] - b["x_m"], a["y_m"] - b["y_m"]) for a, b in zip(h, c))
    # Relayed measurements (coop.rs `relayed_last_s`): own range, or the other's within the link.
    rl = [None, None]
    for a, q, b in zip(h, c, tg):
        own = [math.hypot(a["x_m"] - b["x_m"], a["y_m"] - b["y_m"]) <= SENSOR[0],
               math.hypot(q["x_m"] - b["x_m"], q["y_m"] - b["y_m"]) <= SENSOR[1]]
        linked = math.hypot(a["x_m"] - q["x_m"], a["y_m"] - q["y_m"]) <= LINK
        for m in range(2):
            if own[m] or (linked and own[1 - m]):
                rl[m] = b["t_s"]
    o["keeps_r"] = [t is not None and t >= t_end - LOST_S for t in rl]
    # Restricted regions the target crosses: maximal runs of its samples in A3.
    runs, inside = 0, False
    for b in tg:
        a3 = b["region"] == "A3"
        if a3 and not inside:
            runs += 1
        inside = a3
    o["crossings"] = runs
    o["target_tel"] = sum(0.5 * (tg[i]["ptem_per_km2"] + tg[i + 1]["ptem_per_km2"]) * (tg[i + 1]["t_s"] - tg[i]["t_s"])
                          for i in range(len(tg) - 1)) / t_end
    o["lost_at"] = next((b["t_s"] for a, q, b in zip(h, c, tg) if b["t_s"] >= 300 and max(
        math.hypot(a["x_m"] - b["x_m"], a["y_m"] - b["y_m"]), math.hypot(q["x_m"] - b["x_m"], q["y_m"] - b["y_m"])) > 3000.0), None)
    return o


def tot(o):
    return o["telr"][0] + o["telr"][1]


def geometry_ok(d):
    """Every Gaussian inside the area, its larger sigma >= SIG_MIN (the 3-sigma premise)."""
    return all(max(sx, sy) >= SIG_MIN and min(sx, sy) > 0.2 and AREA[0] <= x <= AREA[1] and AREA[2] <= y <= AREA[3]
               for _, x, y, sx, sy, _ in d)


def alpha_of(side):
    """The spec's rule for alpha on a side-by-side (fixed-disk) flight, to 2 significant figures:
    the mean f_min (per m^2) over the mean d_min (m)."""
    alpha = (sum(side["fmin"]) / len(side["fmin"]) * 1e-6) / (sum(side["dmin"]) / len(side["dmin"]))
    return float(f"{alpha:.2g}")


def holds_37(k0):
    """Claim 37 on the K_tc 0 flight: final radii at the minimum, both within 2 r_ca of the
    target's path on average over [300 s, end], r_ca kept."""
    return (all(r <= R_MIN + 1e-6 for r in k0["final_r"]) and all(t < 2 * R_CA for t in k0["track"])
            and k0["min_sep"] >= R_CA)


def holds_39(c5):
    """Claim 39 on the K_tc 0.5 flight: a radius above 1.1 km and back, each above on < 50 %."""
    return any(c5["grown_back"]) and all(a < 0.5 for a in c5["above"])


def falls(T):
    """Claim 34: the cooperative totals strictly fall at every K_tc step."""
    return all(T[i] > T[i + 1] for i in range(len(T) - 1))


def evaluate(d, ex):
    if not geometry_ok(d):
        return -1000, dict(why="geometry")
    nc = list(ex.map(run, [spec_with(d, "centred", 0.5, 3.1e-12), spec_with(d, "side-by-side", 0.5, 3.1e-12)]))
    if any(v is None for v in nc):
        return -1000, dict(why="side/centred did not fly")
    cen, side = nc
    alpha = alpha_of(side)
    if side["crossings"] != 3:
        return -500, dict(why="crossings", crossings=side["crossings"])
    tc, ts = tot(cen), tot(side)
    if not tc > ts or cen["a3"] + side["a3"]:  # claim 35 (a gate), no member in A3
        return -300 + tc - ts, dict(why="35/A3", alpha=alpha, centred=round(tc, 3), side=round(ts, 3))
    # K_tc 0 and 0.5 next: claims 37 and 39 (gates), then the other four K_tc points.
    co = [None] * 6
    first = [0, 3]
    for i, o in zip(first, ex.map(run, [spec_with(d, "cooperative", K_TC[i], alpha) for i in first])):
        co[i] = o
    if any(co[i] is None for i in first):
        return -1000, dict(why="coop did not fly")
    k0, c5 = co[0], co[3]
    g37, g39 = holds_37(k0), holds_39(c5)
    if not (g37 and g39) or k0["a3"] + c5["a3"] or c5["min_sep"] < R_CA:
        return -200, dict(why="37/39/A3/sep", alpha=alpha, centred=round(tc, 3), side=round(ts, 3),
                          T0=round(tot(k0), 3), T5=round(tot(c5), 3), k0=[k0["final_r"], [round(t) for t in k0["track"]]],
                          grow=[c5["max_r"], c5["above"], c5["grown_back"]])
    rest = [1, 2, 4, 5]
    jobs = [spec_with(d, "cooperative", K_TC[i], alpha) for i in rest]
    if os.environ.get("SUBSET") == "1":
        jobs.append(spec_with(d, "cooperative", 0.5, alpha, subset=False))
    got = list(ex.map(run, jobs))
    if any(v is None for v in got):
        return -1000, dict(why="coop did not fly")
    for i, o in zip(rest, got):
        co[i] = o
    nos = got[4] if len(got) > 4 else None
    T = [tot(o) for o in co]
    ok = {}
    ok[33] = all(t < 1 for t in T + [tc, ts])
    ok[34] = falls(T)
    ok[35] = tc > ts
    ok[36] = all(T[i] < tc and T[i] < ts for i in range(6) if K_TC[i] > 0.3)
    ok[37] = g37
    one = lambda o: sum(o["keeps"]) == 1
    ok[38] = all(all(o["keeps"]) for o in co) and one(cen) and one(side)
    one_r = lambda o: sum(o["keeps_r"]) == 1
    ok["38r"] = all(all(o["keeps_r"]) for o in co) and one_r(cen) and one_r(side)
    ok[39] = g39
    L = lambda o: o["len"][0] + o["len"][1]
    ok[40] = all(L(c5) < L(n) and tot(c5) < tot(n) for n in (cen, side))
    a3 = sum(o["a3"] for o in co + [cen, side])
    sep = all(o["min_sep"] >= R_CA for o in co)
    admissible = ok[33] and ok[34] and ok[35] and ok[37] and ok[39] and a3 == 0 and sep
    held = sum(ok[c] for c in (36, 38, "38r", 40))
    # Partial credit: 33 and 34 point by point (they gate admissibility), then 36, 38, 38r, 40.
    p = (sum(t < 1 for t in T + [tc, ts]) + sum(T[i] > T[i + 1] for i in range(5))
         + 2 * math.tanh(50 * min(T[i] - T[i + 1] for i in range(5)))
         + sum(T[i] < min(tc, ts) for i in range(6) if K_TC[i] > 0.3) + sum(all(o["keeps"]) for o in co)
         + one(cen) + one(side) + sum(all(o["keeps_r"]) for o in co) + one_r(cen) + one_r(side)
         + (L(c5) < min(L(cen), L(side))) + (tot(c5) < min(tc, ts)))
    margin = min(tc, ts) - max(T[2:])  # > 0: every K_tc > 0.3 beats both
    # Claim 38 (own range) shaping: hawk's worst closest approach over the last 100 s of the
    # cooperative flights against its 2 km sensor range.
    m38 = (SENSOR[0] - max(o["end_d"][0] for o in co)) / 1000.0
    sc = ((100 if admissible else 0) + 10 * held + p + 2 * math.tanh(5 * margin) + math.tanh(m38)
          - 2 * max(0, max(T) - 0.99))
    info = dict(adm=admissible, held=[c for c in ok if ok[c]], alpha=alpha, T=[round(t, 3) for t in T],
                centred=round(tc, 3), side=round(ts, 3), keeps=[o["keeps"] for o in co + [cen, side]],
                keeps_r=[o["keeps_r"] for o in co + [cen, side]],
                hawk_end_d=[round(o["end_d"][0]) for o in co + [cen, side]],
                a3=a3, min_sep=[round(o["min_sep"]) for o in co], len=[round(L(o) / 1000, 1) for o in (c5, cen, side)],
                grow=[c5["max_r"], c5["above"], c5["grown_back"]], k0=[k0["final_r"], [round(t) for t in k0["track"]]],
                ttel=round(side["target_tel"], 4), lost_at=c5["lost_at"])
    if nos:
        info["no_subset"] = round(tot(nos), 3)
    return sc, info


def perturb(d, rng, scale, near_share=0.85):
    d = [list(g) for g in d]
    # Mostly (near_share) the Gaussians within 6 km of the target's track (r1-r7, g8, g17 on
    # today's map: the others are beyond the members' reach), now and then any.
    near = [i for i, g in enumerate(d) if g[0] in NEAR]
    picks = set()
    for _ in range(rng.choice([1, 1, 2, 3])):
        picks.add(rng.choice(near) if rng.random() < near_share else rng.randrange(len(d)))
    for i in picks:
        g = d[i]
        g[1] = round(g[1] + rng.gauss(0, 1.0) * scale, 2)
        g[2] = round(g[2] + rng.gauss(0, 1.0) * scale, 2)
        g[3] = round(max(0.3, g[3] * math.exp(rng.gauss(0, 0.12) * scale)), 2)
        g[4] = round(max(0.3, g[4] * math.exp(rng.gauss(0, 0.12) * scale)), 2)
        if rng.random() < 0.3:
            g[5] = round((g[5] + rng.gauss(0, 20) * scale) % 180, 1)
        if max(g[3], g[4]) < SIG_MIN:  # keep the narrated 3-sigma premise
            j = 3 if g[3] >= g[4] else 4
            g[j] = SIG_MIN
    return d


if __name__ == "__main__":
    rng = random.Random(int(sys.argv[1]))
    N = int(sys.argv[2])
    d = json.load(open(sys.argv[3])) if len(sys.argv) > 3 else design_of(COOP)
    with pool() as ex:
        bs, bi = evaluate(d, ex)
        print(json.dumps(dict(i=0, sc=round(bs, 3), d=d, **bi)), flush=True)
        for i in range(1, N + 1):
            nd = perturb(d, rng, float(os.environ.get("SCALE", "1")) * (0.5 if i % 3 else 1.0))
            sc, info = evaluate(nd, ex)
            print(json.dumps(dict(i=i, sc=round(sc, 3), d=nd, **info)), flush=True)
            if sc >= bs:
                d, bs = nd, sc
