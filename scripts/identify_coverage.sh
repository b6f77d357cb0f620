#!/usr/bin/env bash
# Seeded `dwt test` campaigns: error of each method's predicted flutter speed against the loop's eigenvalues
# (the loop as sampled, which the campaign runs) and how often its 95 % interval covers that answer
# (docs/identify.md).
#   scripts/identify_coverage.sh CASE SEEDS [dwt test flags...]
# e.g. scripts/identify_coverage.sh paper-plate 50 --method margin --excitation pluck --noise-percent 5
set -euo pipefail
case="$1"; seeds="$2"; shift 2
dwt="${DWT_BIN:-target/release/dwt}"
out="$(mktemp -d)"
for s in $(seq 1 "$seeds"); do
  "$dwt" test "$case" --seed "$s" --json -o "$out/run" "$@" 2>/dev/null > "$out/$s.json" || echo "{}" > "$out/$s.json"
done
python3 - "$out" "$seeds" "$case" "$*" <<'PY'
import json, sys, math
out, n, case, flags = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
runs = [json.load(open(f"{out}/{s}.json")) for s in range(1, n + 1)]
ok = [r for r in runs if r.get("eigen_flutter_speed_m_s")]
print(f"{case} {flags}: {len(ok)} of {n} campaigns ran")
last = [r["test_points"][-1]["velocity_m_s"] / r["eigen_flutter_speed_m_s"] for r in ok]
if last:
    print(f"  last test point / eigen onset: mean {sum(last)/len(last):.3f}, max {max(last):.3f}")
for m in ["margin", "damping_speed", "damping_dynamic_pressure", "arma"]:
    errs, cover, none, widths = [], 0, 0, []
    for r in ok:
        p = r["methods"][m]
        if p["predicted_flutter_speed_m_s"] is None:
            none += 1
            continue
        errs.append(abs(p["error_percent"]))
        lo, hi = p["interval_95_m_s"]
        hi = math.inf if hi is None else hi
        lo = -math.inf if lo is None else lo
        cover += lo <= r["eigen_flutter_speed_m_s"] <= hi
        widths.append(100 * (hi - lo) / r["eigen_flutter_speed_m_s"])
    if errs:
        errs.sort()
        print(f"  {m:26s} |error| mean {sum(errs)/len(errs):6.2f} %, median {errs[len(errs)//2]:6.2f} %, max {max(errs):6.2f} %, "
              f"within 2 %: {sum(e <= 2 for e in errs)}/{len(ok)}, interval covers: {cover}/{len(ok)}, no prediction: {none}, "
              f"interval width median {sorted(widths)[len(widths)//2]:.2f} % of the answer")
    else:
        print(f"  {m:26s} no prediction in any campaign")
PY
rm -rf "$out"
