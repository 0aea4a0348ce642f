#!/usr/bin/env bash
# The Quick start's first command: installs what the `axxb` executable needs, builds it alone
# (no tests, examples or Python module: scripts/test-all.sh builds those into the same build/
# tree and reuses these objects), then calibrates the bundled ETH robot-arm logs and prints the
# result (JSON on stdout, warnings on stderr). The build's own output goes to build/quickstart.log
# and is shown only when a step fails.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --cli
mkdir -p build
log=build/quickstart.log
step() {
  if ! "$@" >>"$log" 2>&1; then
    tail -n 40 "$log" >&2
    echo "axxb quickstart: '$*' failed; the whole output is in $log" >&2
    exit 2
  fi
}
: >"$log"
echo "axxb quickstart: building build/cli/axxb alone (the libraries and the CLI; log in $log)" >&2
step cmake -S . -B build -DAXXB_BUILD_TESTS=OFF -DAXXB_BUILD_EXAMPLES=OFF
step cmake --build build -j"${JOBS:-2}" --target axxb
exec build/cli/axxb calibrate --hand data/robot_arm_real/hand.tum --eye data/robot_arm_real/eye.tum
