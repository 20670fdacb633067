#!/usr/bin/env bash
# Table I at the paper's protocol (issue 9 item 5): 1 000 episodes of NO, AO, FO, WALL and
# CLUTTER, ARA* (sets A′ and B′) 10 s of CPU per plan. That is about 28 h of one core, far
# more than one working session, and a session's machine keeps nothing outside the git
# repository, so the ARA* cache travels in git: `save` compresses it into
# results/table1_paper/ara_cache.jsonl.gz (about 0.4 kB per episode), and `start`
# restores it before going on from where it was.
#
#   scripts/table1-paper.sh start   # restore the saved cache if runs/ has none, build, run
#                                   # in the background (nice 19, both cores; log in
#                                   # runs/table1_paper.log)
#   scripts/table1-paper.sh save    # the cache (episodes done so far) into results/
#   scripts/table1-paper.sh table   # the table of the episodes done in every situation,
#                                   # from a copy of the cache (the run keeps its lock), into
#                                   # results/table1_paper/
#   scripts/table1-paper.sh status  # episodes cached per situation
set -euo pipefail
cd "$(dirname "$0")/.."

RUN=runs/table1_paper
OUT=results/table1_paper
SAVED=$OUT/ara_cache.jsonl.gz
SITUATIONS=NO,AO,FO,WALL,CLUTTER
ARGS=(experiment table1 --situations "$SITUATIONS" --ara-time-limit 10 --ara-clock cpu)

# Episodes 0..N cached in every situation of the run (ARA* takes them in episode order).
contiguous() {
    python3 - "$1" "$SITUATIONS" <<'EOF'
import json, sys
done = {s: set() for s in sys.argv[2].split(",")}
with open(sys.argv[1]) as f:
    for line in f:
        try:
            l = json.loads(line)
        except ValueError:
            continue  # a line cut short by a kill: recomputed by the run
        if l.get("time_limit_s") == 10.0 and l.get("clock") == "cpu" and l.get("seed") == 0:
            done.setdefault(l["situation"], set()).add(l["episode"])
n = {}
for s in sys.argv[2].split(","):
    k = 0
    while k in done[s]:
        k += 1
    n[s] = k
print(min(n.values()), " ".join(f"{s}={n[s]}({len(done[s])})" for s in n))
EOF
}

case "${1:-}" in
start)
    if pgrep -f "footstepnet.bin experiment table1" >/dev/null; then
        echo "already running"; exit 1
    fi
    mkdir -p "$RUN"
    if [ -f "$SAVED" ] && [ ! -s "$RUN/ara_cache.jsonl" ]; then
        gunzip -c "$SAVED" > "$RUN/ara_cache.jsonl.tmp"
        mv "$RUN/ara_cache.jsonl.tmp" "$RUN/ara_cache.jsonl"
        echo "restored $(wc -l < "$RUN/ara_cache.jsonl") episodes from $SAVED"
    fi
    cargo build --release --quiet
    cp target/release/footstepnet "$RUN/footstepnet.bin"
    nohup taskset -c 0,1 nice -n 19 "$RUN/footstepnet.bin" "${ARGS[@]}" --episodes 1000 \
        --out "$RUN" >> runs/table1_paper.log 2>&1 &
    echo "started (pid $!); log: runs/table1_paper.log"
    ;;
save)
    mkdir -p "$OUT"
    gzip -9 -c "$RUN/ara_cache.jsonl" > "$SAVED.tmp"
    mv "$SAVED.tmp" "$SAVED"
    echo "saved $(gunzip -c "$SAVED" | wc -l) lines to $SAVED"
    ;;
table)
    TMP=$(mktemp -d)
    trap 'rm -rf "$TMP"' EXIT
    cp "$RUN/ara_cache.jsonl" "$TMP/"
    read -r N _ < <(contiguous "$TMP/ara_cache.jsonl")
    if [ "$N" -lt 1 ]; then echo "no episode done in every situation yet"; exit 1; fi
    echo "table of episodes 0..$N"
    cargo build --release --quiet
    target/release/footstepnet "${ARGS[@]}" --episodes "$N" --out "$TMP" > "$TMP/stdout.txt"
    rm -rf "$OUT/figures"; mkdir -p "$OUT/figures"
    cp "$TMP"/episodes.csv "$TMP"/table1.json "$TMP"/table1.md "$OUT/"
    cp "$TMP"/figures/* "$OUT/figures/" 2>/dev/null || true
    cat "$OUT/table1.md"
    ;;
status)
    contiguous "$RUN/ara_cache.jsonl"
    ;;
*)
    sed -n 2,16p "$0"; exit 2
    ;;
esac
