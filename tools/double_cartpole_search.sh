#!/usr/bin/env bash
# The double cart-pole's PPO search (issue 31, "Learning"): RL Zoo has no entry for this plant,
# so a few configurations are trained on the cart-pole study's search seeds 100–103 and ranked.
#
#   bash tools/double_cartpole_search.sh [POLEBENCH] [OUT]
#
# POLEBENCH is the binary (default ./target/release/polebench, built with
# `cargo build --release`), OUT the directory for the runs (default a fresh temp directory).
# Each candidate is a TOML file written into OUT and read by
# `polebench train --plant double-cartpole --config FILE`, so every key it does not set is the
# plant's discrete default (`ppo::plant::defaults`): the cart-pole's discrete settings with a
# 500-step episode and the threshold 475 on the last 100 episodes' mean return.
#
# The table gives, per candidate over the four seeds:
# - solved: seeds whose last-100-episode mean reached 475 within the budget;
# - median steps: the median steps to threshold, an unsolved seed counted at its budget
#   (censored: every unsolved seed sorts above every solved one, and "≥" marks a median that
#   a censored seed decides);
# - greedy mean: the mean over seeds of the 100-episode greedy evaluation's mean return;
# - greedy min: the lowest single greedy episode over the four seeds' 100 each;
# - 500×100: seeds whose greedy evaluation lasted all 500 steps in every one of its 100 episodes;
# - wall/seed: the mean of the runs' own wall time, one thread each, with the load averages
#   printed before and after.
set -euo pipefail

BIN=${1:-./target/release/polebench}
OUT=${2:-$(mktemp -d /tmp/double-cartpole-search.XXXXXX)}
SEEDS=(100 101 102 103)
mkdir -p "$OUT"
[ -x "$BIN" ] || { echo "error: $BIN is not an executable (build with cargo build --release)" >&2; exit 2; }

# name|label|TOML keys over the plant's discrete defaults (one per line after the label).
CANDIDATES=(
  "a|cart-pole discrete defaults, 149 504 steps|budget = 149504"
  "b|defaults, 299 008 steps|budget = 299008"
  "c|299 008 steps, ent_coef 0|budget = 299008
ent_coef = 0.0"
  "d|299 008 steps, γ 0.995, λ 0.98|budget = 299008
gamma = 0.995
gae_lambda = 0.98"
  "e|299 008 steps, 16 envs × 128, 8 minibatches|budget = 299008
num_envs = 16
minibatches = 8"
  "f|299 008 steps, lr 1e-3|budget = 299008
lr = 1e-3"
  "g|448 512 steps|budget = 448512"
  "h|448 512 steps, γ 0.995, λ 0.98, ent_coef 0|budget = 448512
gamma = 0.995
gae_lambda = 0.98
ent_coef = 0.0"
)

echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
for cand in "${CANDIDATES[@]}"; do
  name=${cand%%|*}
  rest=${cand#*|}
  keys=${rest#*|}
  printf 'plant = "double-cartpole"\n%s\n' "$keys" >"$OUT/$name.toml"
  for s in "${SEEDS[@]}"; do
    "$BIN" train --plant double-cartpole --config "$OUT/$name.toml" --seed "$s" \
      --out "$OUT/$name" --force --ignore-load >/dev/null
  done
done
echo "load average after:  $(cut -d' ' -f1-3 /proc/loadavg)"
echo

echo "| candidate | settings | solved | median steps | greedy mean | greedy min | 500×100 | wall/seed |"
echo "|---|---|---|---|---|---|---|---|"
for cand in "${CANDIDATES[@]}"; do
  name=${cand%%|*}
  rest=${cand#*|}
  label=${rest%%|*}
  files=()
  for s in "${SEEDS[@]}"; do files+=("$OUT/$name/seed$s.json"); done
  jq -s -r --arg name "$name" --arg desc "$label" '
    def steps: if .solved then .steps_to_threshold else .env_steps end;
    (map(steps) | sort) as $st
    | (map(select(.solved | not)) | length) as $unsolved
    | (length / 2 | floor) as $h
    | (($st[$h - 1] + $st[$h]) / 2) as $med
    | (if $unsolved >= length - $h then "≥ " else "" end) as $mark
    | "| \($name) | \($desc) | \(map(select(.solved)) | length)/\(length) "
      + "| \($mark)\($med | floor) "
      + "| \((map(.greedy_eval_mean) | add / length) * 100 | round / 100) "
      + "| \(map(.greedy_eval_min) | min) "
      + "| \(map(select(.greedy_eval_min >= 500)) | length)/\(length) "
      + "| \((map(.wall_s) | add / length) * 100 | round / 100) s |"
  ' "${files[@]}"
done
echo
echo "runs and candidate files in $OUT"
