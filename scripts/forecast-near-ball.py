#!/usr/bin/env python3
"""The critic's forecast against plans, with a ball beside the target and without it
(docs/results.md, session 16). Writes /tmp/fc/rows_SEED.json, one row per scene: the
forecast and a 30 ms plan with the ball (fc, plan) and without it (fc0, plan0), the gap
from the ball's edge to the target's centre, the ball's place in the target's frame.

    python3 scripts/forecast-near-ball.py target/release/footstepnet 200 2
"""
import json, math, os, random, subprocess, sys
B = sys.argv[1]; N = int(sys.argv[2]); seed = int(sys.argv[3])
rng = random.Random(seed)
rows = []
def run(args):
    p = subprocess.run([B] + args + ["--json"], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr
while len(rows) < N:
    th0 = rng.uniform(-math.pi, math.pi)
    d = rng.uniform(0.6, 2.0); a = rng.uniform(-math.pi, math.pi)
    bx, by = d*math.cos(a), d*math.sin(a)
    r = rng.uniform(0.03, 0.25)
    gap = rng.uniform(0.03, 0.8)
    phi = rng.uniform(-math.pi, math.pi)  # where the target stands around the ball
    tx, ty = bx + (r+gap)*math.cos(phi), by + (r+gap)*math.sin(phi)
    face = math.atan2(by-ty, bx-tx) + rng.uniform(-0.5, 0.5)   # facing the ball
    common = ["--start", f"0,0,{math.degrees(th0)}", "--obstacle", f"{bx},{by},{r}", "--target", f"{tx},{ty},{math.degrees(face)}"]
    rc, out, err = run(["forecast"] + common)
    if rc != 0: continue
    f = json.loads(out)["candidates"][0]
    rc, out, err = run(["plan", "--budget-ms", "30"] + common)
    if rc not in (0, 1): continue
    p = json.loads(out)
    if not p["valid"]: continue
    # relative position of the ball in the target frame
    c, s = math.cos(face), math.sin(face)
    rx, ry = c*(bx-tx)+s*(by-ty), -s*(bx-tx)+c*(by-ty)
    rc, out, err = run(["forecast", "--start", f"0,0,{math.degrees(th0)}", "--target", f"{tx},{ty},{math.degrees(face)}"])
    f0 = json.loads(out)["candidates"][0]["forecast_steps"]
    rc, out, err = run(["plan", "--budget-ms", "30", "--start", f"0,0,{math.degrees(th0)}", "--target", f"{tx},{ty},{math.degrees(face)}"])
    p0 = json.loads(out)["steps"]
    rows.append(dict(fc0=f0, plan0=p0, method=f["method"], fc=f["forecast_steps"], plan=p["steps"], gap=gap, r=r, rx=rx, ry=ry, dist=math.hypot(tx,ty)))
os.makedirs("/tmp/fc", exist_ok=True)
json.dump(rows, open(f"/tmp/fc/rows_{seed}.json", "w"))
print(f"{len(rows)} scenes in /tmp/fc/rows_{seed}.json")
