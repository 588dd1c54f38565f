#!/bin/sh
# How often the fuzzy controller's diversity input D(g)/D(0) ("init", the default of docs/MODEL.md §5)
# saturates at 1 on the vehicle presets, against D(g)/sqrt(n) ("diag"): faithful MFDE,
# each preset's own settings (seed 1), only the diversity measure changed.
# Usage: sh docs/benchmarks/diversity_saturation.sh MFDE_BINARY WORK_DIR
# Prints preset,measure,generations,saturated,min,median,max of the history's diversity.
set -e
mfde=$1
work=$2
mkdir -p "$work"
for preset in paper-acc-v1 paper-acc-v2 paper-acc-d1 paper-acc-d2 paper-5obj; do
  for measure in init diag; do
    config="$work/$preset-$measure.toml"
    "$mfde" optimize --print-config "$preset" | sed "s/^diversity = \"init\"/diversity = \"$measure\"/" > "$config"
    "$mfde" optimize --config "$config" --out "$work/$preset-$measure" --quiet --threads 1 > /dev/null
    python3 - "$work/$preset-$measure/history.csv" "$preset" "$measure" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
d = [float(r["diversity"]) for r in rows if r["diversity"] not in ("", "nan")]
sat = sum(v >= 1.0 for v in d)
print(f"{sys.argv[2]},{sys.argv[3]},{len(d)},{sat},{min(d):.4f},{statistics.median(d):.4f},{max(d):.4f}")
PY
  done
done
