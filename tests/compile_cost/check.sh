#!/usr/bin/env bash
# The compile cost a user pays: CPU time and peak memory of `g++ -std=c++20 -O2 -c` on one-function
# user programs (tests/compile_cost/*.cpp) and on every example program, each against its budget
# (docs/performance.md, "Compile cost"). Fails when a figure exceeds its budget by more than 50 %.
# Each user program is also linked and run: it checks its one call against an independent reference
# (a closed form, the system that made the data), and a wrong result always fails the check.
# Usage: tests/compile_cost/check.sh [--report-only] [--from BUILD] [CXX]
#   (needs GNU time: Debian package `time`)
# --report-only prints the same table but does not fail on a budget (for rows still known to be over).
# --from BUILD takes every figure from a build configured with CTRLKIT_EXAMPLE_COMPILE_COST=ON (the dev
#   preset), which compiled the programs and the examples at -O2 through measure_compile.sh, and whose
#   tests compile_cost.<program> ran the programs' checks, instead of compiling everything a second time.
#   That build compiled them beside other jobs, which inflates CPU time (by up to 1.5x in CI): a row
#   over its budget there is compiled again once the build is done, as many at a time as there are
#   cores, and the budget applies to that figure (the table shows both).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
report_only=0
from=
while [ $# -gt 0 ]; do
  case "$1" in
    --report-only) report_only=1; shift ;;
    --from) from=$(cd "$2" && pwd); shift 2 ;;
    *) break ;;
  esac
done
cxx=${1:-g++}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# name | source | CPU budget [s] | memory budget [MB]
programs=(
  "include_only|tests/compile_cost/include_only.cpp|10|1000"
  "tv_closed_loop|tests/compile_cost/tv_closed_loop.cpp|60|1500"
  "identify_subspace|tests/compile_cost/subspace_call.cpp|30|1500"
  "sindy_fit|tests/compile_cost/sindy_call.cpp|30|1500"
  "solve_lyapunov|tests/compile_cost/lyapunov_call.cpp|30|1500"
  "solve_care|tests/compile_cost/care_call.cpp|30|1500"
  "solve_qp|tests/compile_cost/qp_call.cpp|30|1500"
  "pde_identify|tests/compile_cost/pde_call.cpp|30|1500"
  "pde_simulate|tests/compile_cost/pde_solve_call.cpp|30|1500"
  "linear_mpc_step|tests/compile_cost/mpc_call.cpp|30|1500"
  "nonlinear_mpc_step|tests/compile_cost/nonlinear_mpc_call.cpp|30|1500"
)
examples=()
for src in "$root"/examples/*/*.cpp; do
  case "$src" in "$root"/examples/common/*) continue ;; esac  # the examples' toolkit, not an example
  examples+=("example_$(basename "$src" .cpp)|${src#"$root"/}|60|2000")
done
rows=("${programs[@]}" "${examples[@]}")
measure() {  # name source: compiles source to $out/name.o, CPU and memory in $out/name.time
  /usr/bin/time -f "%U %S %M" -o "$out/$1.time" "$cxx" -std=c++20 -O2 -I"$root/include" \
    -I"$root/examples" -I/usr/include/eigen3 -DCTRLKIT_DATA_DIR='""' -DCTRLKIT_SOURCE_DIR="\"$root\"" \
    -c "$root/$2" -o "$out/$1.o"
}
export -f measure
export cxx root out
figure_of() { awk '{ printf "%.1f s, %d MB", $1 + $2, $3 / 1024 }' "$out/$1.time"; }  # name
over_budget() {  # name cpu_budget mem_budget: is its figure over either budget?
  awk -v cb="$2" -v mb="$3" '{ exit !($1 + $2 > cb || $3 / 1024 > mb) }' "$out/$1.time"
}

to_compile=()
loaded=()  # "name|figure under the build's load" of the rows that --from compiles again
if [ -n "$from" ]; then
  for row in "${rows[@]}"; do
    IFS='|' read -r name src cpu_budget mem_budget <<<"$row"
    # The object of <dir>/<f>.cpp is <dir>/CMakeFiles/<target>.dir/<f>.cpp.o (a target may have
    # several sources).
    pattern="$from/$(dirname "$src")/CMakeFiles/*.dir/$(basename "$src").o.cost"
    cost=$(compgen -G "$pattern" | head -n 1 || true)
    [ -n "$cost" ] || { echo "compile_cost: no $pattern: build $from with CTRLKIT_EXAMPLE_COMPILE_COST=ON" >&2; exit 1; }
    tail -n 1 "$cost" >"$out/$name.time"
    if over_budget "$name" "$cpu_budget" "$mem_budget"; then
      loaded+=("$name|$(figure_of "$name")")
      to_compile+=("$row")
    fi
  done
else
  to_compile=("${rows[@]}")
fi
[ ${#to_compile[@]} -eq 0 ] || printf '%s\n' "${to_compile[@]}" | cut -d'|' -f1,2 | tr '|' '\n' | xargs -d '\n' -n 2 -P "$(nproc)" bash -c 'measure "$0" "$1"'

status=0
echo "| program | CPU [s] | budget [s] | peak memory [MB] | budget [MB] | | under the build's load |"
echo "|---|---|---|---|---|---|---|"
for row in "${rows[@]}"; do
  IFS='|' read -r name src cpu_budget mem_budget <<<"$row"
  read -r user sys kb <"$out/$name.time"
  verdict=$(awk -v u="$user" -v s="$sys" -v kb="$kb" -v cb="$cpu_budget" -v mb="$mem_budget" 'BEGIN {
    cpu = u + s; mem = int(kb / 1024)
    v = (cpu > 1.5 * cb || mem > 1.5 * mb) ? "FAILS (over 1.5x budget)" : (cpu > cb || mem > mb) ? "over budget" : "met"
    printf "%.1f | %s | %d | %s | %s", cpu, cb, mem, mb, v }')
  under_load=
  for l in "${loaded[@]}"; do [ "${l%%|*}" = "$name" ] && under_load=${l#*|}; done
  echo "| $name | $verdict | $under_load |"
  case "$verdict" in *FAILS*) [ "$report_only" -eq 1 ] || status=1 ;; esac
done

# The user programs' own checks (the simulation one links SUNDIALS CVODE); with --from, ctest ran them.
[ -n "$from" ] && exit $status
for row in "${programs[@]}"; do
  name=${row%%|*}
  "$cxx" "$out/$name.o" -o "$out/$name" -lsundials_cvode -lsundials_nvecserial -lsundials_sunmatrixdense \
    -lsundials_sunlinsoldense
  "$out/$name" || { echo "compile_cost: $name computed a wrong result" >&2; status=1; }
done
exit $status
