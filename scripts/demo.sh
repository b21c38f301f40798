#!/usr/bin/env bash
# `make demo`: runs what livgo can do so far on a built-in sample. Grows with every module
# (simulator -> map -> eval); today: the CLI, the configuration check, time conversions and a
# RINEX summary through the RTKLIB adapter.
set -euo pipefail
build=${1:-build}
livgo="$build/livgo"
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

step() { printf '\n== %s\n' "$*"; }

step "livgo --version"
"$livgo" --version
step "livgo config check --config config/example.yaml"
"$livgo" config check --config "$root/config/example.yaml"
step "livgo config show --config config/example.yaml --set log.level=debug"
"$livgo" config show --config "$root/config/example.yaml" --set log.level=debug
step "livgo time 2017-01-01T00:00:00Z (the last leap second)"
"$livgo" time 2017-01-01T00:00:00Z

sample="$root/tests/data/gnss/sample_rinex2.obs"
step "livgo gnss summary tests/data/gnss/sample_rinex2.obs (built-in sample)"
"$livgo" gnss summary "$sample"
shared="$root/../shared/data/gnss/septentrio_static"
if [ -f "$shared/rover.obs" ]; then
  step "livgo gnss summary ../shared/data/gnss/septentrio_static/rover.obs"
  "$livgo" gnss summary "$shared/rover.obs" --nav "$shared/base.nav"
fi
