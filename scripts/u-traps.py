#!/usr/bin/env python3
"""U-shaped traps ("a U", issue 9) as scene files, and `footstepnet plan` / `ara` over them.

A cup of three walls, drawn either as thin boxes (a goal net, benches; 3-10 cm thick) or
as a chain of overlapping circles (robots standing side by side; radius 8-15 cm), 0.5-1.2 m
between its sides' centre lines, 0.4-1.2 m deep, in a random direction. Kinds, in turn:

  cup     a walk of 2-4 m; the cup stands across the way at 35-65 % of it, its mouth
          towards the start: walking straight at the target leads into it;
  inside  the start stands in the cup 0.2-0.35 m from its bottom, facing it, the target
          1-3 m beyond the bottom: the way out is back through the mouth;
  behind  a walk of 2-4 m to a target 0.2-0.35 m inside the cup's mouth, facing in, the
          mouth away from the start: the way in is round the cup;
  deep    as behind, the target 0.2-0.35 m from the cup's bottom (a ball deep in the
          goal). Not among the default kinds: KINDS=cup,inside,behind,deep to add it.

    python3 scripts/u-traps.py write DIR SEED COUNT
    python3 scripts/u-traps.py plan BINARY DIR COUNT [ARA_SECONDS]
        # taskset -c 1 (CORE=0 for another); with ARA_SECONDS, ARA* sets A and B too (better of the two);
        # PLAN_ARGS="--budget-rounds 3" adds options to `plan`
"""
import json, math, os, random, statistics, subprocess, sys

KINDS = tuple(os.environ.get("KINDS", "cup,inside,behind").split(","))
# More `plan` options, e.g. PLAN_ARGS="--budget-rounds 3" (the same plans on any machine).
EXTRA = os.environ.get("PLAN_ARGS", "").split()
CORE = os.environ.get("CORE", "1")  # the core every command is pinned to


def rot(p, a, o):
    c, s = math.cos(a), math.sin(a)
    return (o[0] + c * p[0] - s * p[1], o[1] + s * p[0] + c * p[1])


def seg_dist(p, a, b):
    ax, ay = b[0] - a[0], b[1] - a[1]
    t = max(0.0, min(1.0, ((p[0] - a[0]) * ax + (p[1] - a[1]) * ay) / (ax * ax + ay * ay)))
    return math.hypot(p[0] - a[0] - t * ax, p[1] - a[1] - t * ay)


def cup_walls(w, d):
    """The cup's three wall segments in its own frame: mouth at x = 0, bottom at x = d."""
    return [((0, -w / 2), (d, -w / 2)), ((0, w / 2), (d, w / 2)), ((d, -w / 2), (d, w / 2))]


def one(rng, kind):
    w, d = rng.uniform(0.5, 1.2), rng.uniform(0.4, 1.2)
    boxes = rng.random() < 0.5
    t = rng.uniform(0.03, 0.1) if boxes else rng.uniform(0.08, 0.15)  # thickness or radius
    dist = rng.uniform(2, 4)
    # In the walk's frame: start at the origin, target at (dist, 0).
    if kind == "cup":
        cx, flip = rng.uniform(0.35, 0.65) * dist - d / 2, 1  # mouth faces the start
        start = (0.0, 0.0, rng.uniform(-30, 30))
        target = (dist, rng.uniform(-0.3, 0.3), rng.uniform(-60, 60))
    elif kind == "inside":
        cx, flip = 0.0, 1
        start = (d - rng.uniform(0.2, 0.35), rng.uniform(-w / 2 + 0.2, w / 2 - 0.2), rng.uniform(-20, 20))
        target = (d + dist - 1.0, rng.uniform(-0.5, 0.5), rng.uniform(-90, 90))
    else:  # behind, deep: the target inside the cup, the mouth pointing away from the start
        # (flipped, the cup's bottom is at cx and its mouth at cx + d)
        u = rng.uniform(0.2, 0.35)
        cx, flip = (dist - d + u, -1) if kind == "behind" else (dist - u, -1)
        start = (0.0, 0.0, rng.uniform(-45, 45))
        target = (dist, rng.uniform(-w / 2 + 0.2, w / 2 - 0.2), rng.uniform(150, 210))
    walls = []
    for a, b in cup_walls(w, d):
        # flip = -1 mirrors the cup so that its mouth is at its far side
        a = (cx + (a[0] if flip > 0 else d - a[0]), a[1])
        b = (cx + (b[0] if flip > 0 else d - b[0]), b[1])
        walls.append((a, b))
    for p in (start, target):
        if min(seg_dist(p[:2], a, b) for a, b in walls) < (t / 2 if boxes else t) + 0.17:
            return None
    heading, origin = rng.uniform(-math.pi, math.pi), (rng.uniform(-1, 1), rng.uniform(-1, 1))
    circles, polygons = [], []
    for a, b in walls:
        if boxes:
            ux, uy = b[0] - a[0], b[1] - a[1]
            n = math.hypot(ux, uy)
            ux, uy = ux / n, uy / n
            h = t / 2
            # grown by h along the wall too, so that the walls overlap at the corners
            pa = (a[0] - h * ux, a[1] - h * uy)
            pb = (b[0] + h * ux, b[1] + h * uy)
            quad = [(pa[0] - h * uy, pa[1] + h * ux), (pb[0] - h * uy, pb[1] + h * ux),
                    (pb[0] + h * uy, pb[1] - h * ux), (pa[0] + h * uy, pa[1] - h * ux)]
            polygons.append([list(rot(q, heading, origin)) for q in quad])
        else:
            n = max(1, math.ceil(math.hypot(b[0] - a[0], b[1] - a[1]) / (1.4 * t)))
            for k in range(n + 1):
                p = (a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n)
                c = rot(p, heading, origin)
                circles.append({"center": list(c), "radius": t})

    def pose(p):
        x, y = rot(p[:2], heading, origin)
        return [x, y, math.radians(p[2]) + heading]

    return {"start": {"foot": rng.choice(["left", "right"]), "pose": pose(start)},
            "target": {"foot": rng.choice(["left", "right"]), "pose": pose(target)},
            "circles": circles, "polygons": polygons}


def write(out, seed, n):
    rng = random.Random(seed)
    for k in range(n):
        kind = KINDS[k % len(KINDS)]
        sc = None
        while sc is None:
            sc = one(rng, kind)
        with open(f"{out}/u{k}.json", "w") as f:
            json.dump(sc, f)


def run(cmd):
    p = subprocess.run(["taskset", "-c", CORE] + cmd, capture_output=True, text=True)
    try:
        return json.loads(p.stdout)
    except ValueError:
        return {"error": p.stderr.strip()}


def plan(b, d, n, ara=None):
    q = lambda a, x: sorted(a)[min(len(a) - 1, round(x * (len(a) - 1)))] if a else float("nan")
    for kind in KINDS:
        ks = [k for k in range(n) if k % len(KINDS) == KINDS.index(kind)]
        steps, el, fv, valid, bad, ours_b, ara_b, ara_fail = [], [], [], 0, [], [], [], 0
        for k in ks:
            f = f"{d}/u{k}.json"
            v = run([b, "plan", "--scene", f, "--json"] + EXTRA)
            if "error" in v:
                bad.append((k, v["error"][:120]))
                continue
            el.append(v["elapsed_ms"])
            if v["valid"]:
                valid += 1
                steps.append(v["steps"])
                fv.append(v["first_valid_ms"])
            else:
                bad.append((k, "; ".join(v["problems"])[:120]))
            if ara is not None:
                best = None
                for s in ("A", "B"):
                    a = run([b, "ara", "--scene", f, "--set", s, "--time-limit", str(ara), "--json"])
                    if a.get("valid"):
                        best = a["steps"] if best is None else min(best, a["steps"])
                if best is None:
                    ara_fail += 1
                elif v.get("valid"):
                    ours_b.append(v["steps"])
                    ara_b.append(best)
        line = (f"{kind}: valid {valid}/{len(ks)}, mean steps "
                f"{statistics.mean(steps) if steps else float('nan'):.2f}, plan p50 {q(el, .5):.2f} "
                f"p95 {q(el, .95):.2f} max {max(el) if el else float('nan'):.2f} ms, first valid "
                f"p50 {q(fv, .5):.2f} p95 {q(fv, .95):.2f} ms")
        if ara is not None and ara_b:
            line += (f"; ARA* ({ara} s, better of A/B) {statistics.mean(ara_b):.2f} against ours "
                     f"{statistics.mean(ours_b):.2f} on {len(ara_b)} scenes "
                     f"({100 * (1 - sum(ours_b) / sum(ara_b)):.2f} % fewer), ARA* failed {ara_fail}")
        print(line, flush=True)
        for k, e in bad:
            print(f"  u{k}: {e}")


if __name__ == "__main__":
    if sys.argv[1:2] == ["write"]:
        write(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
    elif sys.argv[1:2] == ["plan"]:
        plan(sys.argv[2], sys.argv[3], int(sys.argv[4]),
             float(sys.argv[5]) if len(sys.argv) > 5 else None)
    else:
        sys.exit(__doc__)
