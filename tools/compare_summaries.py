# Compares two `loadshare run --json` summaries field by field, skipping the timing fields:
#   python3 tools/compare_summaries.py before.json after.json   (exit 0: identical up to timing)
import json, sys
TIMING = {"wall_time", "wall_time_s", "plan_time", "plan_time_s", "real_time_factor", "realtime_factor", "tick_us",
          "solver_ns", "solver_us", "mean_tick_us", "median_tick_us", "solve_us", "elapsed",
          "loop_time"}
def strip(v, path=""):
    if isinstance(v, dict):
        return {k: strip(x, path + "." + k) for k, x in v.items()
                if not any(t in k for t in TIMING) and "time_s" not in k and "_us" not in k and "_ns" not in k}
    if isinstance(v, list):
        return [strip(x, path) for x in v]
    return v
a, b = (strip(json.load(open(p))) for p in sys.argv[1:3])
def diff(x, y, p=""):
    if type(x) != type(y):
        print(f"{p}: {x!r} != {y!r}"); return 1
    if isinstance(x, dict):
        n = 0
        for k in sorted(set(x) | set(y)):
            if k not in x or k not in y:
                print(f"{p}.{k}: only in {'new' if k not in x else 'old'}"); n += 1
            else:
                n += diff(x[k], y[k], p + "." + k)
        return n
    if isinstance(x, list):
        if len(x) != len(y):
            print(f"{p}: length {len(x)} != {len(y)}"); return 1
        return sum(diff(u, v, f"{p}[{i}]") for i, (u, v) in enumerate(zip(x, y)))
    if x != y:
        print(f"{p}: {x!r} != {y!r}"); return 1
    return 0
n = diff(a, b)
print("identical (up to timing)" if n == 0 else f"{n} differences")
sys.exit(1 if n else 0)
