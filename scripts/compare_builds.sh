#!/usr/bin/env bash
# Two drt-render binaries (an old build and a new one) on the same render, alternated A B B A, so that the host's
# changes of pace and its slot bias hit both alike (on the shared workplace machine the second of two back-to-back
# runs tends to be slower: two builds alternated A B A B, 10 runs each way, came out 1.28x and 1.19x slower in the
# second place). Prints the medians of their render seconds, the median and range of the rounds' new / old ratios,
# the medians of each one's frame / Embree (thread-seconds of the tiles over those inside Embree, from --report: a
# ratio inside one render, which the host's pace moves far less than the seconds), and whether their images are
# byte-identical.
# Usage (from the source folder): scripts/compare_builds.sh [-n ROUNDS] OLD NEW SCENE [drt-render options]
# (default 8 rounds; the options as for drt-render, without --output and --report).
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=8
if [ "${1:-}" = "-n" ]; then
  rounds=${2:-}
  shift 2 || true
fi
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "compare_builds: -n needs a positive number of rounds" >&2; exit 2; }
[ $# -ge 3 ] || { echo "usage: scripts/compare_builds.sh [-n ROUNDS] OLD NEW SCENE [drt-render options]" >&2; exit 2; }
old=$1
new=$2
shift 2
for b in "$old" "$new"; do
  [ -x "$b" ] || { echo "compare_builds: $b: not an executable drt-render" >&2; exit 2; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() { # which binary round
  "$2" "${@:4}" -o "$tmp/$1_$3.exr" --report "$tmp/$1_$3.json" > /dev/null 2> "$tmp/log" ||
    { echo "compare_builds: $2 failed:" >&2; cat "$tmp/log" >&2; exit 2; }
}
for r in $(seq "$rounds"); do
  if [ $((r % 2)) = 1 ]; then run old "$old" "$r" "$@"; run new "$new" "$r" "$@"
  else run new "$new" "$r" "$@"; run old "$old" "$r" "$@"; fi
done
identical=yes
cmp -s "$tmp/old_1.exr" "$tmp/new_1.exr" || identical=no
/usr/bin/python3 - "$tmp" "$rounds" "$identical" <<'EOF'
import json, statistics, sys
tmp, rounds, identical = sys.argv[1], int(sys.argv[2]), sys.argv[3]
def load(which):
    reports = [json.load(open(f"{tmp}/{which}_{r}.json")) for r in range(1, rounds + 1)]
    seconds = [d["seconds"]["render"] for d in reports]
    ts = [d.get("thread_seconds", {}) for d in reports]
    ratio = [t["tiles"] / t["embree"] for t in ts if t.get("embree", 0) > 0]
    return seconds, ratio
old_s, old_r = load("old")
new_s, new_r = load("new")
pairs = sorted(n / o for o, n in zip(old_s, new_s))
print(f"compare_builds: {rounds} rounds, A B B A: old {statistics.median(old_s):.3f} s, new {statistics.median(new_s):.3f} s "
      f"(medians); new / old {statistics.median(pairs):.3f} (median of the rounds, range {pairs[0]:.3f} to {pairs[-1]:.3f})")
if old_r and new_r:
    print(f"compare_builds: frame / Embree old {statistics.median(old_r):.3f}, new {statistics.median(new_r):.3f} (medians)")
else:
    print("compare_builds: frame / Embree: not reported (naive mode without --time-rays)")
print(f"compare_builds: images byte-identical: {identical}")
EOF
