#!/bin/sh
# Compiler launcher for the example programs (CTRLKIT_EXAMPLE_COMPILE_COST): runs the compile command
# it is given and records its CPU time and peak memory in "<object>.cost" ("user sys maxrss-KB"), which
# tests/compile_cost/check.sh --from reads. Without GNU time it only compiles.
#   measure_compile.sh [--compiler CXX] <compiler> <arguments...>
# --compiler CXX compiles with CXX instead of the build's compiler (the user's compiler, CTRLKIT_USER_CXX).
if [ "${1:-}" = "--compiler" ]; then
  cxx=$2
  shift 3
  set -- "$cxx" "$@"
fi
obj=
prev=
for arg in "$@"; do
  [ "$prev" = "-o" ] && obj=$arg
  prev=$arg
done
if [ -x /usr/bin/time ] && [ -n "$obj" ]; then
  exec /usr/bin/time -f "%U %S %M" -o "$obj.cost" "$@"
fi
exec "$@"
