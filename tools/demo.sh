#!/bin/sh
# What `tools/quickstart.sh demo` runs once the build is done: checks the bundled model factory,
# then runs the paper's two examples as scenarios in virtual time (contract net on the simulator).
set -eu
BUILD="${1:-build}"
R="$BUILD/daemon/roboclean"
"$R" map check config/factory.map --zones config/factory.zones.toml
"$R" scenario run config/scenarios/paper-initial.toml
"$R" scenario run config/scenarios/paper-additional.toml
