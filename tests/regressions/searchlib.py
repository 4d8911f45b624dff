# Test-only: what the scenario searches (tests/regressions/ch*_search.py) share: the `sortie`
# binary they fly (env S, a release build), the shipped specs they start from, one scratch
# directory removed at exit, flying one spec text with `sortie run`, setting a spec text's
# mission seed, and the worker pool
# (env TH threads, default 2: each worker waits on one `sortie run` process).
import atexit, contextlib, json, os, re, shutil, subprocess, sys, tempfile
from concurrent.futures import ThreadPoolExecutor

S = os.environ["S"]
SPECS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../specs/")
RUNS = tempfile.mkdtemp(prefix="sortie-search")
atexit.register(shutil.rmtree, RUNS, True)


def spec(name):
    """The text of specs/NAME.mission."""
    with open(SPECS + name + ".mission") as f:
        return f.read()


@contextlib.contextmanager
def flown(txt, fmt="json", err_chars=500):
    """Fly the spec text `txt` with `sortie run --format FMT`. Yields None when the run fails
    (its stderr, cut to err_chars, goes to our stderr), else (stdout, the output directory),
    which holds one trajectory file per entity and is removed when the block ends."""
    d = tempfile.mkdtemp(dir=RUNS)
    try:
        sp = os.path.join(d, "s.mission")
        with open(sp, "w") as f:
            f.write(txt)
        out = subprocess.run([S, "run", sp, "--out", d + "/o", "--format", fmt],
                             capture_output=True, text=True)
        if out.returncode:
            print(out.stderr[:err_chars], file=sys.stderr)
            yield None
        else:
            yield out.stdout, d + "/o"
    finally:
        shutil.rmtree(d, True)


SEED = re.compile(r"^  seed \d+$", re.M)


def at_seed(txt, seed):
    """The spec text `txt` with its mission seed (the sensor-noise seed) replaced by `seed`."""
    t, n = SEED.subn(f"  seed {seed}", txt, count=1)
    assert n == 1, "the spec has no mission seed line"
    return t


def trajectory(out_dir, name):
    """The JSON trajectory file of entity NAME."""
    with open(f"{out_dir}/{name}.json") as f:
        return json.load(f)


def pool():
    return ThreadPoolExecutor(int(os.environ.get("TH", "2")))
