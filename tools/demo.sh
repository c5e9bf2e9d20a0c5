#!/bin/sh
# What `tools/quickstart.sh demo` runs once the build is done. Until the scenario runner and the
# daemon land, this checks the bundled factory and prints the paper's estimates on it.
set -eu
BUILD="${1:-build}"
R="$BUILD/daemon/roboclean"
"$R" map check config/factory.map --zones config/factory.zones.toml
for robot in 1 2 3; do
  "$R" map estimate config/factory.map --robot "$robot" --zone 13 11 45 19
done
