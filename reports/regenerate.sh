#!/usr/bin/env bash
# Regenerates every committed report from the repository root: `bash reports/regenerate.sh [OUT]`.
# OUT (default: reports) is where the reports are written; a copy elsewhere lets a change be diffed
# against the committed files. Seeds, profiles and problems are those the committed reports name.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-reports}"
read -r -a po <<< "${POSTURE_OPT:-posture-opt}"  # e.g. POSTURE_OPT="python -m posture_opt.cli"
compare() {  # compare PROBLEM OUT_SUBDIR PROFILE... (FORMATS=png,svg for an SVG of every figure too)
    local problem="$1" dir="$2"; shift 2
    local args=(--formats "${FORMATS:-png}")
    for p in "$@"; do args+=(--solver "solvers/$p.yaml"); done
    rm -rf "${out:?}/$dir"
    "${po[@]}" compare "problems/$problem.yaml" "${args[@]}" --seed 0 --out "$out/$dir" > /dev/null
}
rm -rf "${out:?}/paper"
"${po[@]}" reproduce --out "$out/paper" > /dev/null
compare balanced-case1 balanced/case1 ipopt grid-coarse ga-tuned
compare balanced-case3 balanced/case3 ipopt grid-coarse ga-tuned
compare g1-push-fixed g1-push/fixed ipopt grid-coarse ga-tuned
compare g1-push-max g1-push/max ipopt grid-coarse ga-tuned
compare paper-case3-upright paper-case3-upright ipopt grid ga-tuned
compare pareto-case1-case3 pareto-case1-case3 nsga2 ipopt-eps
compare pareto-push-margin pareto-push-margin nsga2 ipopt-eps
compare push-max-least-motion push-max-least-motion ipopt ga-tuned
FORMATS=png,svg compare push-max push-max ipopt grid-coarse ga-tuned
rm -rf "${out:?}/sweep-box-height"
"${po[@]}" sweep problems/push-box.yaml --solver solvers/ipopt.yaml --seed 0 --param box_distance_m=0.40:0.60:5 \
    --param box_height_m=0.50:0.90:9 --out "$out/sweep-box-height" > /dev/null
