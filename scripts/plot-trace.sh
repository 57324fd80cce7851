#!/usr/bin/env bash
# Turns a cncfnn-sim CSV trace into PNG figures like the paper's:
#   PREFIX-force.png    controlled force and reference vs time, axial depth
#   PREFIX-feed.png     feed rate and override (commanded, applied) vs time
#   PREFIX-learning.png E vs time (log scale) with the learning phase
# Usage: scripts/plot-trace.sh TRACE.csv [PREFIX]   (PREFIX defaults to TRACE without .csv)
# A daemon recording (lcm-logger) is plotted the same way after
#   build/tools/cncfnn-lcm2csv RUN.lcmlog RUN.csv
set -euo pipefail
if [[ $# -lt 1 || $# -gt 2 ]]; then
  echo "usage: $0 TRACE.csv [PREFIX]" >&2
  exit 2
fi
csv=$1
prefix=${2:-${csv%.csv}}
[[ -r $csv ]] || { echo "$0: cannot read $csv" >&2; exit 2; }
header=$(head -n 1 "$csv")
expected="t_s,x_mm,axial_depth_mm,radial_depth_mm,fx_n,fy_n,fz_n,controlled_force_n,reference_n,override_command_pct,override_applied_pct,feed_mm_per_min,phase,cost,fault_flags,cutting,supervisor_mode"
[[ $header == "$expected" ]] || { echo "$0: $csv is not a cncfnn-sim trace (header differs)" >&2; exit 2; }
command -v gnuplot > /dev/null || { echo "$0: gnuplot not found (scripts/install-deps.sh installs it)" >&2; exit 1; }

# gnuplot wants numbers: phase names -> 0 frozen, 1 ebp, 2 sn, 3 converged.
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
awk -F, 'NR > 1 { p = ($13 == "ebp") ? 1 : ($13 == "sn") ? 2 : ($13 == "converged") ? 3 : 0;
                  e = ($14 > 0) ? $14 : 1e-12;
                  print $1, $3, $8, $9, $10, $11, $12, p, e, sqrt($5 * $5 + $6 * $6) }' "$csv" > "$tmp"
title=$(basename "$prefix")
# A trace converted from a daemon LCM log (tools/cncfnn-lcm2csv) has no cut depth.
depth_series=", \"$tmp\" using 1:2 axes x1y2 with lines lw 1 lc rgb \"#2ca02c\" title \"axial depth\""
if ! awk -F, 'NR > 1 && $3 != "nan" { found = 1; exit } END { exit !found }' "$csv"; then depth_series=""; fi

gnuplot <<GP
set datafile separator " "
set terminal pngcairo size 1200,700 noenhanced
set grid
set key top left
set xlabel "time [s]"

set output "${prefix}-force.png"
set title "${title}: cutting force"
set ylabel "force [N]"
set y2label "axial depth [mm]"
set y2tics
set ytics nomirror
plot "$tmp" using 1:10 with lines lc rgb "#c0c0c0" title "measured resultant Fxy", \
     "$tmp" using 1:3 with lines lw 2 lc rgb "#1f77b4" title "controlled force", \
     "$tmp" using 1:4 with lines dt 2 lw 2 lc rgb "#d62728" title "reference"${depth_series}

set output "${prefix}-feed.png"
set title "${title}: feed rate"
set ylabel "feed [mm/min]"
set y2label "override [%]"
plot "$tmp" using 1:7 with lines lw 2 lc rgb "#1f77b4" title "actual feed", \
     "$tmp" using 1:5 axes x1y2 with steps lc rgb "#ff7f0e" title "override commanded", \
     "$tmp" using 1:6 axes x1y2 with steps lc rgb "#9467bd" title "override applied (PMC)"

set output "${prefix}-learning.png"
set title "${title}: learning signal E and phase (0 frozen, 1 EBP, 2 SN, 3 converged)"
set ylabel "E"
set logscale y
set y2label "phase"
set y2range [-0.5:3.5]
set y2tics 1
plot "$tmp" using 1:9 with lines lw 2 lc rgb "#1f77b4" title "E", \
     "$tmp" using 1:8 axes x1y2 with steps lw 2 lc rgb "#d62728" title "phase"
GP
echo "wrote ${prefix}-force.png ${prefix}-feed.png ${prefix}-learning.png"
