#!/usr/bin/env bash
# Issue 17, goal 2, step 1: every mfde algorithm on the vehicle problem itself.
# Presets paper-5obj and paper-acc-v1 (road 1, population 80, 240 generations: the
# presets' defaults), seeds 1..=11, one run at a time. Run directories go under
# $RUNS (default /tmp/vehicle-runs/<preset>/<algorithm>/<seed>), not into git.
# Usage: MFDE_FMU=.../Vehicle5Dof.fmu [ALGORITHMS="mfde-hv ..."] docs/benchmarks/vehicle_runs.sh [mfde-binary]
set -euo pipefail
MFDE=${1:-/work/main/target/release/mfde}
RUNS=${RUNS:-/tmp/vehicle-runs}
SEEDS=${SEEDS:-$(seq 1 11)}
: "${MFDE_FMU:?set MFDE_FMU to Vehicle5Dof.fmu}"
export MFDE_FMU
for preset in paper-acc-v1 paper-5obj; do
  for algorithm in ${ALGORITHMS:-mfde mfde-plus mfde-hv nsga2 gde3}; do
    for seed in $SEEDS; do
      out="$RUNS/$preset/$algorithm/$seed"
      if [[ -f "$out/run.json" ]] && grep -q '"outcome": "finished"' "$out/run.json"; then continue; fi
      rm -rf "$out"; mkdir -p "$(dirname "$out")"
      case "$algorithm" in
        nsga2|gde3)
          # The presets set MFDE's cr/mutation/diversity/repair, which mfde refuses for
          # nsga2 and gde3: run the preset's printed configuration without those lines.
          cfg="$RUNS/$preset-$algorithm.toml"
          "$MFDE" optimize --print-config "$preset" \
            | grep -Ev '^(cr|mutation|diversity|repair) *=' >"$cfg"
          "$MFDE" optimize --config "$cfg" --algorithm "$algorithm" --seed "$seed" --quiet --out "$out" ;;
        *)
          "$MFDE" optimize --preset "$preset" --algorithm "$algorithm" --seed "$seed" --quiet --out "$out" ;;
      esac
    done
  done
done
