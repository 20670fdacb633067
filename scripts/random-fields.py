#!/usr/bin/env python3
"""Random RoboCup fields as scene files, and `footstepnet plan` over them (docs/results.md,
session 16): a 9 x 6 m KidSize field's goal posts, nets and the border 0.75 m beyond the
lines as thin boxes, 6-10 robots (circles of radius 0.1-0.2 m), a walk of 4-8 m from near
one goal.

    python3 scripts/random-fields.py write DIR SEED COUNT
    python3 scripts/random-fields.py plan BINARY DIR COUNT   # taskset -c 1, --json
"""
import json, math, random, statistics, subprocess, sys


def box(x0, y0, x1, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


FIELD = []
for s in (-1, 1):
    gx = 4.5 * s
    FIELD += [box(gx - 0.05, -1.35, gx + 0.05, -1.25), box(gx - 0.05, 1.25, gx + 0.05, 1.35)]
    lo, hi = sorted((gx, gx + 0.6 * s))
    FIELD += [box(lo, 1.25, hi, 1.3), box(lo, -1.3, hi, -1.25)]
    bx = 5.1 * s
    FIELD.append(box(bx - 0.03, -1.3, bx + 0.03, 1.3))
FIELD += [box(-5.5, 3.7, 5.5, 3.75), box(-5.5, -3.75, 5.5, -3.7),
          box(-5.55, -3.7, -5.5, 3.7), box(5.5, -3.7, 5.55, 3.7)]


def write(d, seed, n):
    rng = random.Random(seed)
    for k in range(n):
        while True:
            sx, sy = rng.uniform(-4.2, -3), rng.uniform(-2, 2)
            a, dist = rng.uniform(-0.8, 0.8), rng.uniform(4, 8)
            tx, ty = sx + dist * math.cos(a), sy + dist * math.sin(a)
            if abs(ty) < 2.7 and tx < 4.0:
                break
        circ, m = [], rng.randint(6, 10)
        while len(circ) < m:
            c = (rng.uniform(-4.5, 4.5), rng.uniform(-3, 3), rng.uniform(0.1, 0.2))
            if all(math.hypot(c[0] - x, c[1] - y) > c[2] + 0.3 for x, y in ((sx, sy), (tx, ty))):
                circ.append(c)
        sc = {"start": {"foot": "left", "pose": [sx, sy, math.radians(rng.uniform(-90, 90))]},
              "target": {"foot": "right", "pose": [tx, ty, math.radians(rng.uniform(-90, 90))]},
              "circles": [{"center": [x, y], "radius": r} for x, y, r in circ],
              "polygons": FIELD}
        with open(f"{d}/f{k}.json", "w") as f:
            json.dump(sc, f)


def plan(b, d, n):
    steps, el, fv, valid = [], [], [], 0
    for k in range(n):
        p = subprocess.run(["taskset", "-c", "1", b, "plan", "--scene", f"{d}/f{k}.json", "--json"],
                           capture_output=True, text=True)
        v = json.loads(p.stdout)
        el.append(v["elapsed_ms"])
        if v["valid"]:
            valid += 1
            steps.append(v["steps"])
            fv.append(v["first_valid_ms"])
    q = lambda a, x: sorted(a)[min(len(a) - 1, round(x * (len(a) - 1)))]
    print(f"valid {valid}/{n}, mean steps {statistics.mean(steps):.2f}, plan p50 {q(el, .5):.2f} "
          f"p95 {q(el, .95):.2f} ms, first valid p50 {q(fv, .5):.2f} p95 {q(fv, .95):.2f} ms")


if __name__ == "__main__":
    if sys.argv[1:2] == ["write"]:
        write(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
    elif sys.argv[1:2] == ["plan"]:
        plan(sys.argv[2], sys.argv[3], int(sys.argv[4]))
    else:
        sys.exit(__doc__)
