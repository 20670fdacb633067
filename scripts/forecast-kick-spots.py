#!/usr/bin/env python3
"""Kick spots round a ball: which one `footstepnet forecast` picks, against the best of
30 ms plans of each (docs/results.md, session 16). OLD and NEW are two builds' binaries.

    python3 scripts/forecast-kick-spots.py OLD_BINARY target/release/footstepnet 60 7
"""
import json, math, random, subprocess, sys
OLD, NEW, N, seed = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
rng = random.Random(seed)
def js(b, args):
    p = subprocess.run([b] + args + ["--json"], capture_output=True, text=True)
    return p.returncode, (json.loads(p.stdout) if p.stdout.strip() else None)
reg = {"old": [], "new": []}; err = {"old": [], "new": []}; n = 0
while n < N:
    th0 = rng.uniform(-180, 180); d = rng.uniform(0.8, 2.0); a = rng.uniform(-math.pi, math.pi)
    bx, by, r = d*math.cos(a), d*math.sin(a), rng.uniform(0.03, 0.15)
    tg = []
    for k in range(4):
        g = rng.uniform(0.05, 0.3); phi = rng.uniform(-math.pi, math.pi)
        tx, ty = bx+(r+g)*math.cos(phi), by+(r+g)*math.sin(phi)
        tg.append((tx, ty, math.degrees(math.atan2(by-ty, bx-tx))))
    base = ["--start", f"0,0,{th0}", "--obstacle", f"{bx},{by},{r}"]
    plans = []
    for t in tg:
        rc, v = js(NEW, ["plan", "--budget-ms", "30"] + base + ["--target", f"{t[0]},{t[1]},{t[2]}"])
        plans.append(v["steps"] if v and v["valid"] else None)
    if None in plans: continue
    targs = sum((["--target", f"{t[0]},{t[1]},{t[2]}"] for t in tg), [])
    ok = True
    res = {}
    for name, b in (("old", OLD), ("new", NEW)):
        rc, v = js(b, ["forecast"] + base + targs)
        if rc != 0 or v["best"] is None: ok = False; break
        res[name] = v
    if not ok: continue
    n += 1
    for name, v in res.items():
        reg[name].append(plans[v["best"]] - min(plans))
        err[name] += [abs(c["forecast_steps"] - p) for c, p in zip(v["candidates"], plans)]
for name in reg:
    r = reg[name]
    print(f"{name}: {len(r)} scenes, wrong pick {sum(1 for x in r if x > 0)}, mean regret {sum(r)/len(r):.2f} steps, max {max(r)}, mean |forecast - plan| {sum(err[name])/len(err[name]):.2f}")
