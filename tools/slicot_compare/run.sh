#!/usr/bin/env bash
# SLICOT's n4sid through Octave on the DaISy records and the benchmark's shapes (slicot_n4sid.m).
# Usage: tools/slicot_compare/run.sh DAISY_DIR [REPETITIONS]
# Needs octave-cli and Octave's control package (Debian: apt-get install octave octave-control); when
# either is missing it says so and exits 0, so that a machine without Octave skips the comparison.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
daisy=${1:?usage: run.sh DAISY_DIR [REPETITIONS]}
reps=${2:-21}
if ! command -v octave-cli >/dev/null 2>&1; then
  echo "octave-cli not found: SLICOT comparison skipped (apt-get install octave octave-control)"
  exit 0
fi
if ! octave-cli --no-gui --quiet --eval "pkg load control" >/dev/null 2>&1; then
  echo "Octave's control package not found: SLICOT comparison skipped (apt-get install octave-control)"
  exit 0
fi
daisy=$(cd "$daisy" && pwd)
cd "$here"
exec octave-cli --no-gui --quiet --eval "slicot_n4sid('$daisy', $reps)"
