#!/usr/bin/env bash
# Reproduce the figures of docs/design.md for one hand (about 25 min for the SSG, 45 for the SoftHand on 2 cores).
#   scripts/design_study.sh ssg|softhand [RUNS_DIR]
# Every step resumes: re-running after a kill continues where it stopped.
set -euo pipefail
HAND=${1:?usage: scripts/design_study.sh ssg|softhand [RUNS_DIR]}
RUNS=${2:-runs}
# Ten design-set objects (every fifth) held out of the designs, to evaluate the catalogs on objects they never saw.
HELD=mustard_bottle,banana,pear,windex_bottle,power_drill,adjustable_wrench,medium_clamp,baseball,dice,rubiks_cube
case "$HAND" in
  ssg) TABLE=1A,1B,1C; ORIGINAL=OS ;;
  softhand) TABLE=2A,2B,2C,2D; ORIGINAL=none ;;
  *) echo "unknown hand $HAND" >&2; exit 2 ;;
esac
R=$RUNS/$HAND

# 1. GA on the quasi-static objective, all 300 pairs; clustered (all pairs, and without the held-out objects).
scoop-gym design --hand "$HAND" --method ga --objects design --orientations 6 --seed 0 --out "$R"
scoop-gym cluster "$R"
scoop-gym cluster "$R" --exclude "$HELD" --prefix gii- --out "$R/catalog-holdout"
# 2. Random search and CMA-ES with the GA's evaluations per pair, on the first 120 pairs.
scoop-gym design --hand "$HAND" --method ga --optimizer random --budget-match "$R" --limit 120 --out "$R-random"
scoop-gym design --hand "$HAND" --method ga --optimizer cmaes --budget-match "$R" --limit 120 --out "$R-cmaes"
python scripts/compare_runs.py "$R" "$R-random" "$R-cmaes"
# 3. Fidelity: quasi-static score vs dynamic success, 50 pairs x (design + catalog + 2 random) x 5 trials.
scoop-gym fidelity "$R" --pairs 50 --random 2 --trials 5
# 4. Rollout-designed catalog: random search on the dynamic success rate (24 designs x 2 trials per pair),
#    one wall direction per kept object.
scoop-gym design --hand "$HAND" --method rollout-search --objects design --exclude "$HELD" --orientations 1 \
    --out "$R-rollout"
scoop-gym cluster "$R-rollout" --prefix roll-
# 5. Every catalog on the held-out objects (the env's own scenes: object facing the wall, random wall angle).
scoop-gym evaluate --hand "$HAND" \
    --scoops "$R/catalog-holdout/catalog.json,$R-rollout/catalog/catalog.json,$TABLE,$ORIGINAL" \
    --objects "$HELD" --trials 5 --wall-angles 2 --seed 100 --out "$R-heldout/results.json"
python scripts/catalog_report.py "$R-heldout/results.json" gii- roll- "$TABLE" "$ORIGINAL"
