#!/usr/bin/env python3
"""Test-only peer tool for `checker/tests/rtamt.rs`: RTAMT's discrete-time STL robustness.

    cross.py CORPUS.json OUT.json   evaluate every case of a corpus written by the Rust test
    cross.py --bench N              RTAMT's speed (samples/s) on the benchmark's signals

A corpus is {"cases": [{"spec": "<RTAMT STL>", "vars": {"name": [values...]}, "at": i}]}:
signals sampled at the instants 0, 1, 2, ... (one sample per time unit); the output is
{"rho": [value at instant `at` of each case]} (null where RTAMT gives no finite value), and
{"version": RTAMT's version}.
"""
import json
import math
import sys
import time

import rtamt


def evaluate(spec_text, variables):
    spec = rtamt.StlDiscreteTimeOfflineSpecification()
    for name in variables:
        spec.declare_var(name, 'float')
    spec.spec = spec_text
    spec.parse()
    n = len(next(iter(variables.values())))
    data = {'time': list(range(n))}
    data.update(variables)
    return spec.evaluate(data)


def run_corpus(corpus_path, out_path):
    with open(corpus_path) as f:
        corpus = json.load(f)
    rho = []
    for case in corpus['cases']:
        out = evaluate(case['spec'], case['vars'])
        value = dict((int(t), v) for t, v in out).get(case['at'])
        rho.append(value if value is not None and math.isfinite(value) else None)
    try:
        from importlib.metadata import version
        ver = version('rtamt')
    except Exception:  # pragma: no cover - metadata missing
        ver = 'unknown'
    with open(out_path, 'w') as f:
        json.dump({'rho': rho, 'version': ver}, f)


def bench(n):
    # The signals of `checker/benches/checker.rs`: d(t) = 1000 + 900 sin(t/50) + 50 cos(t/7),
    # e(t) = 1000 + 900 cos(t/37), t = 0.1 s · k. RTAMT's discrete time counts samples, so the
    # 800 s window is 8000 samples.
    t = [0.1 * k for k in range(n)]
    d = [1000 + 900 * math.sin(s / 50) + 50 * math.cos(s / 7) for s in t]
    e = [1000 + 900 * math.cos(s / 37) for s in t]
    specs = [
        ('always_d_ge_250m', 'always (d >= 250.0)'),
        ('eventually_0_800s_d_le_100m', 'eventually[0,8000] (d <= 100.0)'),
        ('always_3_atoms_or_and', 'always ((d >= 250.0) or ((d <= 2000.0) and (e >= 300.0)))'),
    ]
    for name, text in specs:
        best = []
        for _ in range(3):
            start = time.perf_counter()
            evaluate(text, {'d': d, 'e': e})
            best.append(time.perf_counter() - start)
        best.sort()
        med = best[1]
        print(f'rtamt {name}: {n} samples, median {med:.3f} s of 3: {n / med:.3g} samples/s')


if __name__ == '__main__':
    if len(sys.argv) == 3 and sys.argv[1] == '--bench':
        bench(int(sys.argv[2]))
    elif len(sys.argv) == 3:
        run_corpus(sys.argv[1], sys.argv[2])
    else:
        sys.exit(__doc__)
