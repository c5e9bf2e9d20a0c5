#!/bin/sh
# What `tools/quickstart.sh demo` runs once the build is done: checks the bundled model factory,
# runs the paper's two examples as scenarios in virtual time, then starts the robocleand service
# on config/roboclean.sim.toml (simulated factory in real time, emulated NIR sensors on the
# robots, the web dashboard), drives it through the CLI and keeps it running until Ctrl-C
# (or for DEMO_SECONDS seconds, then prints the alerts and tasks and stops).
set -eu
BUILD="${1:-build}"
R="$BUILD/daemon/roboclean"
D="$BUILD/daemon/robocleand"
"$R" map check config/factory.map --zones config/factory.zones.toml
"$R" scenario run config/scenarios/paper-initial.toml
"$R" scenario run config/scenarios/paper-additional.toml

echo
echo "== robocleand on the simulated factory (config/roboclean.sim.toml) =="
TMP="$(mktemp -d)"
mkdir -p "$TMP/conf.d" "$TMP/run"
# A drop-in for the demo: any free port, so a robocleand already on 8377 does not clash.
printf '[api]\nlisten = ["127.0.0.1:0"]\n' >"$TMP/conf.d/50-demo.toml"
# With Debian's mosquitto installed, a broker of the demo's own on a free loopback port, and
# robocleand publishing the fleet on it (docs/mqtt.md).
MQTT_PORT=""
if command -v mosquitto >/dev/null 2>&1; then
  MQTT_PORT="$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')"
  printf 'listener %s 127.0.0.1\nallow_anonymous true\n' "$MQTT_PORT" >"$TMP/mosquitto.conf"
  mosquitto -c "$TMP/mosquitto.conf" >"$TMP/mosquitto.log" 2>&1 &
  BROKER=$!
  printf '[mqtt]\nbroker = "mqtt://127.0.0.1:%s"\nclient_id = "demo"\n' "$MQTT_PORT" \
    >"$TMP/conf.d/60-mqtt.toml"
fi
STATE_DIRECTORY="$TMP/state" LOGS_DIRECTORY="$TMP/logs" RUNTIME_DIRECTORY="$TMP/run" \
  "$D" --config config/roboclean.sim.toml --conf-dir "$TMP/conf.d" 2>"$TMP/robocleand.log" &
PID=$!
trap 'kill "$PID" ${BROKER:-} 2>/dev/null || true; rm -rf "$TMP"' EXIT
i=0
until [ -S "$TMP/run/api.sock" ] && [ -f "$TMP/state/api-token" ]; do
  i=$((i + 1))
  if [ "$i" -gt 100 ]; then cat "$TMP/robocleand.log"; exit 1; fi
  sleep 0.05
done
C() { # C COMMAND ARGS...: the CLI, talking to this robocleand over its Unix socket
  cmd="$1"
  shift
  "$R" "$cmd" "$@" --socket "$TMP/run/api.sock" --token-file "$TMP/state/api-token"
}
sleep 0.3 # the robot agents find their robots just after the service is ready
C status
C zones
C tasks add "next to the coffee roaster" --within 2h
C tasks add "Sieve corner" --priority 0 --within 30m
sleep 2
C robots
C tasks
URL="$(C status | sed -n 's/^api: \(http:[^,]*\).*/\1/p')"
echo
echo "== dashboard: $URL/  (token for changes: $TMP/state/api-token) =="
echo "   The sieve corner has peanut flour on it: when the robot cleaning it passes over, its"
echo "   emulated NIRONE raises an allergen alert and an urgent task for the zone."
if [ -n "$MQTT_PORT" ]; then
  echo "   MQTT (Home Assistant discovery and the roboclean/v1 topics) on the demo's broker:"
  echo "     mosquitto_sub -h 127.0.0.1 -p $MQTT_PORT -t 'roboclean/#' -t 'homeassistant/#' -v"
  echo "     mosquitto_pub -h 127.0.0.1 -p $MQTT_PORT -t roboclean/v1/zones/8/clean -m PRESS"
fi
if [ -n "${DEMO_SECONDS:-}" ]; then
  sleep "$DEMO_SECONDS"
  C alerts
  C tasks
else
  echo "   Ctrl-C stops robocleand."
  trap 'echo' INT
  wait "$PID" || true
fi
kill -TERM "$PID" 2>/dev/null || true
wait "$PID" 2>/dev/null || true
echo "robocleand log:"
cat "$TMP/robocleand.log"
