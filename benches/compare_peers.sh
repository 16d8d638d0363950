#!/usr/bin/env bash
# strahl next to its peers on the canonical scene (../shared/peers/SCENE.md), in one run:
# RUNS rounds, each the peers' benchmark once (Embree, Mitsuba, POV-Ray;
# ../shared/peers/run_all.sh --runs 1) followed by `strahl bench` on both meshes and both
# backends, so that a machine whose speed drifts during the run (shared VMs do) affects
# every renderer alike; then one table of medians over the rounds with every row's ratio
# to Embree rtcIntersect1 (medium BVH).
#   benches/compare_peers.sh [RUNS]      (default 3; needs ../shared and a release build)
# With STRAHL_BACKPORTS=1 each round also benches the GPU path on the newer lavapipe of
# Debian's bookworm-backports (benches/lavapipe_backports.sh), one more row per mesh.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS="${1:-3}"
SHARED="$(cd .. && pwd)/shared"
[ -d "$SHARED/peers" ] || { echo "compare_peers: $SHARED/peers is not here" >&2; exit 1; }
OUT=/tmp/strahl-peers
mkdir -p "$OUT"
cargo build --release --quiet
: > "$OUT/strahl.jsonl"
for r in $(seq 1 "$RUNS"); do
  bash "$SHARED/peers/run_all.sh" --runs 1 --no-validate > "$OUT/peers.$r.md" 2> "$OUT/peers.$r.log"
  for mesh in bunny dragon; do
    ./target/release/strahl bench "$SHARED/bench/$mesh.toml" --backend both --frames 5 --json >> "$OUT/strahl.jsonl"
    if [ "${STRAHL_BACKPORTS:-0}" = 1 ]; then
      benches/lavapipe_backports.sh ./target/release/strahl bench "$SHARED/bench/$mesh.toml" \
        --backend gpu --frames 5 --json >> "$OUT/strahl.jsonl"
    fi
  done
done
python3 - "$OUT/strahl.jsonl" "$OUT"/peers.*.md <<'PY'
import json, statistics, sys
from collections import defaultdict
peers = defaultdict(lambda: defaultdict(list))
for path in sys.argv[2:]:
    for line in open(path):
        cells = [c.strip() for c in line.strip().strip('|').split('|')]
        if len(cells) == 11 and cells[0] in ('bunny', 'dragon'):
            mesh, peer, variant = cells[0], cells[1], cells[2]
            row = peers[(mesh, peer, variant)]
            row['build'].append(float(cells[4]))
            row['render'].append(float(cells[6]))
            row['mrays'].append(float(cells[9]))
peers = {k: {f: statistics.median(v) for f, v in row.items()} | {'runs': len(row['mrays'])}
         for k, row in peers.items()}
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
print("| mesh | renderer | variant | build s | render s | Mrays/s | x Embree rtcIntersect1 |")
print("|---|---|---|---:|---:|---:|---:|")
for mesh in ('bunny', 'dragon'):
    ref = peers.get((mesh, 'embree', 'rtcIntersect1, medium BVH'))
    kinds = sorted({(r['backend'], r['adapter']) for r in rows if mesh in r['scene']},
                   key=lambda k: (k[0] != 'gpu', k[1]))
    for backend, adapter in kinds:
        sel = [r for r in rows if mesh in r['scene'] and r['backend'] == backend and r['adapter'] == adapter]
        m = statistics.median(r['mrays_per_s'] for r in sel)
        b = statistics.median(r['build_s'] for r in sel)
        f = statistics.median(r['frame_s'] for r in sel)
        name = 'strahl GPU (%s)' % sel[0]['adapter'] if backend == 'gpu' else 'strahl CPU twin (%s)' % sel[0]['adapter']
        ratio = m / ref['mrays'] if ref else float('nan')
        print(f"| {mesh} | {name} | packed BVH2, {len(sel)} runs | {b:.3f} | {f:.3f} | {m:.1f} | {ratio:.2f} |")
    for (pm, peer, variant), v in sorted(peers.items()):
        if pm != mesh:
            continue
        ratio = v['mrays'] / ref['mrays'] if ref else float('nan')
        print(f"| {mesh} | {peer} | {variant}, {v['runs']} runs | {v['build']:.3f} | {v['render']:.3f} | {v['mrays']:.1f} | {ratio:.2f} |")
PY
