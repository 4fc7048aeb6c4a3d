#!/usr/bin/env bash
# The compile cost a user pays: CPU time and peak memory of `g++ -std=c++20 -O2 -c` on one-function
# user programs (tests/compile_cost/*.cpp) and on every example program, each against its budget
# (docs/performance.md, "Compile cost"). Fails when a figure exceeds its budget by more than 50 %.
# Usage: tests/compile_cost/check.sh [--report-only] [CXX]   (needs GNU time: Debian package `time`)
# --report-only prints the same table but exits 0 (for rows still known to be over budget).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
report_only=0
if [ "${1:-}" = "--report-only" ]; then report_only=1; shift; fi
cxx=${1:-g++}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# name | source | CPU budget [s] | memory budget [MB]
budgets=(
  "include_only|tests/compile_cost/include_only.cpp|10|1000"
  "tv_closed_loop|tests/compile_cost/tv_closed_loop.cpp|60|1500"
  "identify_subspace|tests/compile_cost/subspace_call.cpp|30|1500"
  "sindy_fit|tests/compile_cost/sindy_call.cpp|30|1500"
  "solve_lyapunov|tests/compile_cost/lyapunov_call.cpp|30|1500"
)
for src in "$root"/examples/*/*.cpp; do
  budgets+=("example $(basename "$src" .cpp)|${src#"$root"/}|60|2000")
done

measure() {  # name source -> "name cpu_seconds peak_MB" in $out
  local name=$1 src=$2 log="$out/$(echo "$1" | tr ' ' '_').time"
  /usr/bin/time -f "%U %S %M" -o "$log" "$cxx" -std=c++20 -O2 -DNDEBUG -I"$root/include" -I"$root/examples" \
    -I/usr/include/eigen3 -DCTRLKIT_DATA_DIR='""' -DCTRLKIT_SOURCE_DIR="\"$root\"" \
    -c "$root/$src" -o "$out/$(echo "$1" | tr ' ' '_').o"
}
export -f measure
export cxx root out
printf '%s\n' "${budgets[@]}" | cut -d'|' -f1,2 | tr '|' '\n' | xargs -d '\n' -n 2 -P "$(nproc)" bash -c 'measure "$0" "$1"'

status=0
printf '| program | CPU [s] | budget [s] | peak memory [MB] | budget [MB] | |\n|---|---|---|---|---|---|\n'
for row in "${budgets[@]}"; do
  IFS='|' read -r name src cpu_budget mem_budget <<<"$row"
  read -r user sys kb <"$out/$(echo "$name" | tr ' ' '_').time"
  cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.1f", u + s }')
  mb=$((kb / 1024))
  verdict=met
  awk -v c="$cpu" -v b="$cpu_budget" 'BEGIN { exit !(c > b) }' && verdict="over budget"
  [ "$mb" -gt "$mem_budget" ] && verdict="over budget"
  if awk -v c="$cpu" -v b="$cpu_budget" -v m="$mb" -v mb="$mem_budget" 'BEGIN { exit !(c > 1.5 * b || m > 1.5 * mb) }'; then
    verdict="FAILS (over 1.5x budget)"
    status=1
  fi
  printf '| %s | %s | %s | %s | %s | %s |\n' "$name" "$cpu" "$cpu_budget" "$mb" "$mem_budget" "$verdict"
done
[ "$report_only" -eq 1 ] && exit 0
exit $status
