#!/usr/bin/env bash
# The ablation of arai-tachi-robust's parts (docs/beyond.md): each shipped scenario that runs
# arai-tachi-robust, copied with variants beside it — issue 28's `identify = false`,
# `rest_band_m = 0`, `interval_ends = false`, a fixed reserve (`reserve_accel = reserve_min =
# 0.5`), `integral_preset = false`, all of them off (the round-2 design); issue 38's
# `sampling_reserve = false` and the absolute reserve before it (0.5 / 0.05 / 0.05
# m/s², no sampling reserve) — run with `pathtrack run --json` (one run) or `pathtrack
# montecarlo --csv` (a study), one table row per controller.
#
#   scripts/ablation-robust.sh [BIN] [SCENARIO...]
#
# BIN defaults to target/release/pathtrack; the scenarios default to the issue's list.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$root/target/release/pathtrack}
shift || true
scenarios=("$@")
if [ ${#scenarios[@]} -eq 0 ]; then
  scenarios=(beyond_nominal_full beyond_friction_full beyond_initial_error_full beyond_payload
             beyond_heavy_full mismatch_inertia mc_mismatch mc_friction_full untuned_placeholder)
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '| scenario | controller | completed | max error (p95) | peak above start (p95) | time / plan (p95) |\n'
printf '|---|---|---|---|---|---|\n'
for name in "${scenarios[@]}"; do
  src=$root/scenarios/$name.toml
  f=$tmp/$name.toml
  # The variants beside the scenario's own controllers (without its bounds).
  sed -e "s#\.\./models#$root/models#g" -e '/^\[expect/,$d' "$src" > "$f"
  for v in "robust-no-identify:identify = false" "robust-no-rest:rest_band_m = 0.0" \
           "robust-node-sets:interval_ends = false" \
           "robust-fixed-reserve:reserve_accel = 0.5|reserve_min = 0.5" \
           "robust-no-preset:integral_preset = false" \
           "robust-round2:identify = false|rest_band_m = 0.0|interval_ends = false|integral_preset = false|reserve_accel = 0.5|reserve_min = 0.5|sampling_reserve = false" \
           "robust-no-sampling:sampling_reserve = false" \
           "robust-absolute-reserve:reserve_accel = 0.5|reserve_min = 0.05|reserve_doubt = 0.05|sampling_reserve = false"; do
    grep -q "^\[controller.${v%%:*}\]" "$f" && continue
    printf '\n[controller.%s]\nkind = "arai-tachi-robust"\nomega = 60.0\n%s\n' "${v%%:*}" \
      "$(printf '%s' "${v#*:}" | tr '|' '\n')" >> "$f"
  done
  if grep -q '^\[montecarlo\]' "$f"; then
    "$bin" montecarlo "$f" --csv "$tmp/$name.csv" > /dev/null 2>&1
    mode=csv
  else
    "$bin" run --no-record --json "$f" > "$tmp/$name.json"
    mode=json
  fi
  python3 - "$name" "$mode" "$tmp/$name" <<'PY'
import csv, json, math, sys
name, mode, base = sys.argv[1:]
def p95(v):
    v = sorted(v)
    k = 0.95 * (len(v) - 1)
    f = math.floor(k)
    c = min(f + 1, len(v) - 1)
    return v[f] + (v[c] - v[f]) * (k - f)
if mode == "csv":
    rows = list(csv.DictReader(open(base + ".csv")))
    for r in rows:
        r["time_ratio"] = r["time_ratio"] or "nan"
else:
    rows = json.load(open(base + ".json"))["runs"]
    for r in rows:
        t = r.get("completion_time_s")
        r["time_ratio"] = t / r["plan_duration_s"] if t else float("nan")
names = []
for r in rows:
    if r["controller"] not in names:
        names.append(r["controller"])
for c in names:
    rr = [r for r in rows if r["controller"] == c]
    done = sum(1 for r in rr if r["status"] == "completed")
    mx = p95([float(r["max_normal_error_m"]) for r in rr]) * 1e3
    pk = p95([float(r["peak_excess_m"]) for r in rr]) * 1e3
    tr = [float(r["time_ratio"]) for r in rr if not math.isnan(float(r["time_ratio"]))]
    t = "%.3f" % p95(tr) if len(tr) == len(rr) else ("%.3f of %d completed" % (p95(tr), len(tr)) if tr else "-")
    print("| %s | %s | %d/%d | %.4f mm | %.4f mm | %s |" % (name, c, done, len(rr), mx, pk, t))
PY
done
