#!/bin/sh
# Figures for the daemon: resident memory and CPU of robocleand with 50 simulated robots polled
# at 1 Hz for a minute (one simulation step per second), then control-API latency under an
# offered load of 200 requests/s (needs curl). Usage: bench/daemon_bench.sh [BUILD] [SECONDS=60]
set -eu
BUILD="${1:-build}"
SECONDS_RUN="${2:-60}"
TMP="$(mktemp -d)"
trap 'kill "$PID" 2>/dev/null || true; rm -rf "$TMP"' EXIT
# A 100 x 40 hall: 50 bases along the top row (every other cell), open floor below.
{
  echo "100 40 50 1000"
  row=""
  for i in $(seq 0 49); do row="${row}BE"; done
  echo "$row"
  for y in $(seq 1 39); do printf 'E%.0s' $(seq 1 100); echo; done
} >"$TMP/hall.map"
cat >"$TMP/hall.zones.toml" <<ZONES
[[zones]]
id = 1
name = "Hall west"
rect = [0, 20, 50, 40]
[[zones]]
id = 2
name = "Hall east"
rect = [50, 20, 100, 40]
ZONES
cat >"$TMP/bench.toml" <<CONF
config_version = 1
[backend.simulator]
map = "hall.map"
step_period = "1s"
[factory]
zones_file = "hall.zones.toml"
[fleet]
poll_interval = "1s"
[api]
listen = ["127.0.0.1:0"]
socket = "$TMP/api.sock"
[paths]
state_dir = "$TMP/state"
[log]
level = "warn"
CONF
"$BUILD/daemon/robocleand" --config "$TMP/bench.toml" 2>"$TMP/log" &
PID=$!
until [ -S "$TMP/api.sock" ]; do sleep 0.05; done
sleep 2
ticks() { awk '{print $14 + $15}' "/proc/$PID/stat"; }
rss() { awk '/VmRSS/ {print $2}' "/proc/$PID/status"; }
HZ="$(getconf CLK_TCK)"
t0="$(ticks)"
sleep "$SECONDS_RUN"
t1="$(ticks)"
polls="$(curl -s --unix-socket "$TMP/api.sock" http://x/metrics | awk '/^roboclean_polls_total/ {print $2}')"
robots="$(curl -s --unix-socket "$TMP/api.sock" http://x/api/v1/status | sed 's/.*"total":\([0-9]*\).*/\1/')"
echo "idle fleet: $robots robots, $polls polls so far; over ${SECONDS_RUN} s: CPU" \
  "$(awk "BEGIN {printf \"%.2f\", ($t1 - $t0) * 100 / $HZ / $SECONDS_RUN}")% of one core, RSS $(rss) kB"
PORT="$(grep -o 'http://127.0.0.1:[0-9]*' "$TMP/log" | head -1 | cut -d: -f3)"
if [ -z "$PORT" ]; then
  PORT="$(curl -s --unix-socket "$TMP/api.sock" http://x/api/v1/status | grep -o '127.0.0.1:[0-9]*' | cut -d: -f2)"
fi
t2="$(ticks)"
"$BUILD/bench/api_load" 127.0.0.1 "$PORT" "$TMP/state/api-token" 200 10
t3="$(ticks)"
echo "during the load: CPU $(awk "BEGIN {printf \"%.1f\", ($t3 - $t2) * 100 / $HZ / 10.1}")% of one core;" \
  "after it: RSS $(rss) kB"
