#!/bin/sh
# Figures for the daemon: start-up time, resident memory and CPU of robocleand with simulated
# robots polled at 1 Hz for a minute (one simulation step per second), then control-API latency
# under an offered load (needs curl).
#   bench/daemon_bench.sh [BUILD] [SECONDS=60] [ROBOTS=50] [STREAMS=32]
# The load runs twice: alone, then with STREAMS dashboards' event streams open (0: once).
# ROBOTS=50: a 100 x 40 hall, 200 requests/s. ROBOTS=1000: a 1000 x 1000 floor with the bases
# along the top row, 1,000 requests/s (the scale issue's mode).
set -eu
BUILD="${1:-build}"
SECONDS_RUN="${2:-60}"
ROBOTS="${3:-50}"
STREAMS="${4:-32}"
TMP="$(mktemp -d)"
trap 'kill "$PID" $(cat "$TMP/streams" 2>/dev/null) 2>/dev/null || true; rm -rf "$TMP"' EXIT
if [ "$ROBOTS" = 1000 ]; then
  W=1000 H=1000 RATE=1000
  # Conveyor lines every 20 rows with gaps every 50 cells, as in bench/core_bench.
  awk -v w=$W -v h=$H 'BEGIN {
    print w, h, 1000, 1000
    for (y = 0; y < h; ++y) {
      row = ""
      for (x = 0; x < w; ++x)
        row = row (y == 0 ? "B" : (y % 20 == 0 && x % 50 > 2) ? "O" : "E")
      print row
    }
  }' >"$TMP/hall.map"
  WEST="[0, 501, 500, 519]" EAST="[500, 501, 1000, 519]"
elif [ "$ROBOTS" = 50 ]; then
  W=100 H=40 RATE=200
  # A 100 x 40 hall: 50 bases along the top row (every other cell), open floor below.
  {
    echo "100 40 50 1000"
    row=""
    for i in $(seq 0 49); do row="${row}BE"; done
    echo "$row"
    for y in $(seq 1 39); do printf 'E%.0s' $(seq 1 100); echo; done
  } >"$TMP/hall.map"
  WEST="[0, 20, 50, 40]" EAST="[50, 20, 100, 40]"
else
  echo "daemon_bench: ROBOTS is 50 or 1000" >&2
  exit 2
fi
cat >"$TMP/hall.zones.toml" <<ZONES
[[zones]]
id = 1
name = "Hall west"
rect = $WEST
[[zones]]
id = 2
name = "Hall east"
rect = $EAST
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
started="$(date +%s.%N)"
"$BUILD/daemon/robocleand" --config "$TMP/bench.toml" 2>"$TMP/log" &
PID=$!
until [ -S "$TMP/api.sock" ]; do sleep 0.05; done
listening="$(date +%s.%N)"
online() { curl -s --unix-socket "$TMP/api.sock" http://x/api/v1/status | sed -n 's/.*"online":\([0-9]*\).*/\1/p'; }
until [ "$(online)" = "$ROBOTS" ]; do sleep 0.05; done
all_online="$(date +%s.%N)"
echo "start-up: API listening after $(awk "BEGIN {printf \"%.2f\", $listening - $started}") s," \
  "all $ROBOTS robots online after $(awk "BEGIN {printf \"%.2f\", $all_online - $started}") s"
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
"$BUILD/bench/api_load" 127.0.0.1 "$PORT" "$TMP/state/api-token" "$RATE" 10
t3="$(ticks)"
echo "during the load: CPU $(awk "BEGIN {printf \"%.1f\", ($t3 - $t2) * 100 / $HZ / 10.1}")% of one core;" \
  "after it: RSS $(rss) kB"
[ "$STREAMS" -gt 0 ] || exit 0
# As many dashboards: each holds /api/v1/events open, as the page does.
for i in $(seq 1 "$STREAMS"); do
  curl -sN "http://127.0.0.1:$PORT/api/v1/events" -o "$TMP/events.$i" &
  echo $! >>"$TMP/streams"
done
sleep 2
t4="$(ticks)"
"$BUILD/bench/api_load" 127.0.0.1 "$PORT" "$TMP/state/api-token" "$RATE" 10
t5="$(ticks)"
sleep 1
kill $(cat "$TMP/streams") 2>/dev/null || true
wait $(cat "$TMP/streams") 2>/dev/null || true
rm -f "$TMP/streams"
events="$(cat "$TMP"/events.* | grep -c '^data:' || true)"
served="$(for f in "$TMP"/events.*; do grep -q '^data:' "$f" && echo "$f"; done | wc -l)"
echo "with $STREAMS event streams open: CPU $(awk "BEGIN {printf \"%.1f\", ($t5 - $t4) * 100 / $HZ / 10.1}")%" \
  "of one core; $served of $STREAMS streams got events, $((events / STREAMS)) events and" \
  "$(($(cat "$TMP"/events.* | wc -c) / STREAMS / 1024)) KiB each on average; RSS $(rss) kB"

