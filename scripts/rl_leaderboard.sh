#!/usr/bin/env bash
# The runs behind docs/leaderboard.md (SSG hand, seed 0; residual PPO on ScoopGrasp-v0 seeds 0-2): training, evaluation on 100 episodes, reference policies.
#   scripts/rl_leaderboard.sh grasp      # ScoopGrasp-v0: PPO and SAC residual, PPO from scratch, scripted, random
#   scripts/rl_leaderboard.sh select     # ScoopSelect-v0 (PPO + VoxNet on the dataset) and ScoopDesign-v0 (PPO)
#   scripts/rl_leaderboard.sh select-more  # ScoopSelect-v0 on the SoftHand (2A-2D) and the designed SSG catalog
# Needs runs/ssg/data, runs/ssg/novel-data and runs/ssg/selector.pt (README: collect, train-selector); select-more
# needs runs/softhand/{data,novel-data,selector.pt} (docs/experiments.md) and runs/pipeline-ssg (scoop-gym pipeline).
set -euo pipefail
SG=${SCOOP_GYM:-scoop-gym}
OUT=${OUT:-runs/rl}
B=$OUT/baselines
mkdir -p "$B"
newest() { ls -d "$OUT"/"$1"* | sort | tail -1; }

case "${1:-}" in
grasp)
  for seed in 0 1 2; do
    $SG train --algo ppo --env ScoopGrasp-v0 --hand ssg --seed $seed --out "$OUT"
    $SG eval "$(newest ScoopGrasp-v0_ppo_ssg_s${seed}_)" --episodes 100
  done
  $SG eval --baseline scripted --env ScoopGrasp-v0 --hand ssg --episodes 100 --out "$B/grasp-scripted.json"
  $SG eval --baseline random --env ScoopGrasp-v0 --hand ssg --episodes 100 --out "$B/grasp-random.json"
  $SG train --algo sac --env ScoopGrasp-v0 --hand ssg --seed 0 --out "$OUT"
  $SG eval "$(newest ScoopGrasp-v0_sac_ssg_s0_)" --episodes 100
  $SG train --algo ppo --env ScoopGrasp-v0 --hand ssg --seed 0 --out "$OUT" --tag scratch \
      --hyperparams env_wrapper=null "policy_kwargs={net_arch: [64, 64]}"
  $SG eval "$(ls -d "$OUT"/ScoopGrasp-v0_ppo_ssg_s0_*_scratch | sort | tail -1)" --episodes 100
  ;;
select)
  $SG train --algo ppo --env ScoopSelect-v0 --hand ssg --seed 0 --out "$OUT"
  RUN=$(newest ScoopSelect-v0_ppo_ssg_s0_)
  $SG eval "$RUN" --episodes 100 --env-kwargs dataset=runs/ssg/novel-data --out "$RUN/eval-novel-table.json" \
      --selection-test runs/ssg/novel-data --model runs/ssg/selector.pt --train runs/ssg/data
  $SG eval "$RUN" --episodes 100 --env-kwargs dataset=null objects=novel --out "$RUN/eval-live-novel.json"
  for b in cnn best-average random; do
    $SG eval --baseline $b --env ScoopSelect-v0 --hand ssg --episodes 100 --env-kwargs dataset=null objects=novel \
        --model runs/ssg/selector.pt --train runs/ssg/data --out "$B/select-live-novel-$b.json"
  done
  $SG train --algo ppo --env ScoopDesign-v0 --hand ssg --seed 0 --out "$OUT"
  $SG eval "$(newest ScoopDesign-v0_ppo_ssg_s0_)" --episodes 100
  for b in ga cmaes random; do
    $SG eval --baseline $b --env ScoopDesign-v0 --hand ssg --episodes 100 --out "$B/design-$b.json"
  done
  $SG train --algo ppo --env ScoopDesign-v0 --hand ssg --seed 0 --out "$OUT" --steps 80000 --tag long
  $SG eval "$(ls -d "$OUT"/ScoopDesign-v0_ppo_ssg_s0_*_long | sort | tail -1)" --episodes 100
  ;;
select-more)
  # name DATA NOVEL MODEL HAND TAG LIVE_SCOOPS: PPO on DATA, then the table and live comparisons with the CNN MODEL
  compare() {
    local name=$1 data=$2 novel=$3 model=$4 hand=$5 tag=$6 scoops=$7
    $SG train --algo ppo --env ScoopSelect-v0 --hand "$hand" --seed 0 --out "$OUT" --env-kwargs dataset="$data" \
        ${tag:+--tag "$tag"}
    local run
    run=$(ls -d "$OUT"/ScoopSelect-v0_ppo_"$hand"_s0_*${tag:+_$tag} | sort | tail -1)
    $SG eval "$run" --episodes 100 --env-kwargs dataset="$novel" --out "$run/eval-novel-table.json" \
        --selection-test "$novel" --model "$model" --train "$data"
    local live="dataset=null objects=novel${scoops:+ scoops=$scoops}"
    # shellcheck disable=SC2086  # $live is several KEY=VALUE words
    $SG eval "$run" --episodes 100 --env-kwargs $live --out "$run/eval-live-novel.json"
    for b in cnn best-average random; do
      # shellcheck disable=SC2086
      $SG eval --baseline $b --env ScoopSelect-v0 --hand "$hand" --episodes 100 --env-kwargs $live \
          --model "$model" --train "$data" --out "$B/select-$name-live-novel-$b.json"
    done
  }
  compare softhand runs/softhand/data runs/softhand/novel-data runs/softhand/selector.pt softhand "" ""
  compare designed runs/pipeline-ssg/data runs/pipeline-ssg/novel-data runs/pipeline-ssg/selector.pt ssg designed \
      runs/pipeline-ssg/design/catalog/catalog.json,OS
  ;;
*) echo "usage: $0 grasp|select|select-more" >&2; exit 2 ;;
esac
