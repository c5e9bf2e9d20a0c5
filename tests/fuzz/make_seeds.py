#!/usr/bin/env python3
"""Writes the seed corpora of tests/fuzz/corpus/ from the examples in config/ and the Neato
cassettes, plus hand-made edge inputs. Run from the repository root; the output is committed."""
import json
import pathlib
import struct

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = ROOT / "tests/fuzz/corpus"
RS = b"\x1e"  # the part separator of multi-part inputs (tests/fuzz/fuzz_support.hpp)


def put(target, name, data):
    d = OUT / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data if isinstance(data, bytes) else data.encode())


def copy(target, name, path, edit=lambda s: s):
    put(target, name, edit((ROOT / path).read_text()))


# Maps: both examples, and edges of the header.
copy("factory_map", "factory.map", "config/factory.map")
copy("factory_map", "paper-10x10.map", "config/paper-10x10.map")
put("factory_map", "tiny.map", "2\n1\n1\n0\nBE\n")
put("factory_map", "no-cells.map", "3\n3\n1\n0\n")
put("factory_map", "huge-header.map", "10000\n10000\n1\n0\nB\n")
put("factory_map", "negative.map", "-1\n2\n1\n0\nBE\n")

# Zones, config, scenarios.
copy("zones_toml", "factory.zones.toml", "config/factory.zones.toml")
put("zones_toml", "one.toml", '[[zones]]\nid = 1\nname = "a"\naliases = ["x"]\nrect = [0, 0, 2, 2]\n')
put("zones_toml", "bad-rect.toml", '[[zones]]\nid = 9223372036854775807\nrect = [5, 5, -1, 2147483648]\n')
copy("config_toml", "roboclean.sim.toml", "config/roboclean.sim.toml")
copy("config_toml", "roboclean.neato.toml", "config/roboclean.neato.toml")
copy("config_toml", "roboclean.valetudo.toml", "config/roboclean.valetudo.toml")
put("config_toml", "minimal.toml", 'config_version = 1\n[api]\nlisten = ["127.0.0.1:0"]\n')
for s in ("paper-initial.toml", "paper-additional.toml"):
    copy("scenario_toml", s, f"config/scenarios/{s}", lambda t: t.replace('"../', '"'))
put("scenario_toml", "small.toml",
    'map = "paper-10x10.map"\nseed = 3\nstart = "06:30"\n[[zones]]\nid = 1\nrect = [0, 0, 3, 3]\n'
    '[[tasks]]\nid = 1\nzone = 1\ndeadline = 100\n[[faults]]\nat = 5\nrobot = 1\nkind = "offline"\n')

# Neato: each cassette as the sequence of its replies; state replies alone.
def reply(r):
    head = f'{r["status"]}\n' + "".join(f"{k}: {v}\n" for k, v in r.get("headers", {}).items())
    if "body_json" in r:
        body = json.dumps(r["body_json"])
    else:
        body = r.get("body", "")
    return (head + "\n" + body).encode()


for c in sorted((ROOT / "tests/neato_client/cassettes").glob("*.json")):
    inter = json.loads(c.read_text())["interactions"]
    put("neato_client", c.stem, RS.join(reply(i["response"]) for i in inter if "response" in i))
    for n, i in enumerate(inter):
        body = i.get("response", {}).get("body_json")
        if isinstance(body, dict) and "state" in body:
            put("neato_state", f"{c.stem}-{n}.json", json.dumps(body))
put("neato_client", "retry-after-huge", b"429\nRetry-After: 9223372036854775807\n\n{}")
put("neato_state", "nulls.json", '{"result":"ok","state":null,"details":null,"meta":null}')

# Durations, times of day, HTTP dates.
for n, t in enumerate(["1h30m", "250ms", "5s", "1d", "06:30", "23:59", "Sun, 06 Nov 1994 08:49:37 GMT",
                       "Mon, 29 Feb 2016 23:59:60 GMT", "99999999999999999d"]):
    put("time", f"seed-{n}", t)


# NIRONE: point count byte, then one reply per command the client writes.
def nirone_session(points, values, lamp_off_dark=True):
    replies = [b"Ready", b"Type: NIRONE S2.0", b"HW: 2", b"Serial: EMU-0001", b"FW: 1.0",
               b"Min: 1.550e+03", b"Max: 1.950e+03"]
    replies += [b"OK"] * points + [b"OK", b"E0: 3.00e+01"]
    block = b"".join(struct.pack("<f", v) for v in values)
    replies += [b"OK", b"Busy\rMeasurement ready", block, b"Temperature: 3.20e+01"]
    return bytes([points]) + RS.join(r + b"\r" if r is not block else r for r in replies)


put("nirone", "four-points", nirone_session(4, [0.5, 0.25, 0.75, 0.125]))
put("nirone", "one-point", nirone_session(1, [0.5]))
put("nirone", "refusal", bytes([2]) + RS.join([b"Ready\r", b"Error 3\r"]))
put("nirone", "nan-block", nirone_session(2, [float("nan"), 1.0]))

# Spectra and the model.
csv = (ROOT / "config/nir/materials.csv").read_text().splitlines()
put("spectra_csv", "materials-head.csv", "\n".join(csv[:4]) + "\n")
put("spectra_csv", "quoted.csv", 'label,"1550 nm","1552 nm"\n"peanut",0.5,0.6\n,0.1,0.2\n')
copy("model_file", "allergen-model.json", "config/nir/allergen-model.json")
copy("model_file", "allergen-model-v1.json", "tests/nir_sensor/data/allergen-model-v1.json")

# API requests: "METHOD /path?query\nbody", several per input.
api = {
    "status": "GET /api/v1/status",
    "add-task": 'POST /api/v1/tasks\n{"zone": 2, "priority": 1, "deadline": "30m"}',
    "tasks-query": "GET /api/v1/tasks?state=queued&limit=5",
    "zone-add-delete": 'POST /api/v1/zones\n{"id": 40, "name": "new", "rect": [0, 0, 2, 2]}'
                       '\x1eDELETE /api/v1/zones/40',
    "speech": 'POST /api/v1/speech\n{"phrase": "clean next to the coffee roaster"}',
    "cancel": 'POST /api/v1/tasks\n{"zone": 3}\x1eDELETE /api/v1/tasks/1\x1eGET /api/v1/tasks/1',
    "alerts": "GET /api/v1/alerts?all=true&limit=3\x1ePOST /api/v1/alerts/1/ack",
    "misc": "GET /api/v1/robots\x1eGET /api/v1/robots/1\x1eGET /api/v1/auctions?limit=2"
            "\x1eGET /api/v1/map\x1eGET /api/v1/sensors\x1eGET /metrics\x1eGET /api/v1/zones",
    "big-id": "GET /api/v1/tasks/-99999999999999999999",
    "zone-put": 'POST /api/v1/zones\n{"name": "new", "rect": [0, 0, 2, 2]}'
                '\x1ePUT /api/v1/zones/61\n{"name": "moved", "aliases": ["a"], "rect": [1, 1, 3, 3]}',
    "ack-note": 'POST /api/v1/alerts/1/ack\n{"note": "wiped \u00e4"}\x1eGET /api/v1/alerts/1',
    "record": "GET /api/v1/record?format=csv&from=2024-05-01&limit=2"
              "\x1eGET /api/v1/record?after=alert:0&to=2099-01-01T00:00:00Z",
}
for name, text in api.items():
    put("api_controller", name, text)

# Speaker adaptation transforms: what mllr_solve writes for the en-us model (3 streams of 13),
# one stream of 39, and one cut short.
def mllr(streams, offset=0.0):
    t = f"1\n{len(streams)}\n"
    for size in streams:
        t += f"{size}\n"
        for row in range(size):
            t += " ".join("1.000000" if row == col else "0.000000" for col in range(size)) + " \n"
        t += " ".join(f"{offset:f}" for _ in range(size)) + " \n"
        t += " ".join("1.000000" for _ in range(size)) + " \n"
    return t


put("mllr_file", "en-us.mllr", mllr([13, 13, 13], 0.25))
put("mllr_file", "one-stream.mllr", mllr([39]))
put("mllr_file", "cut-short.mllr", mllr([13, 13, 13])[:700])

# Valetudo: the replies recorded from the real server, in the order the target asks.
def fixture(name):
    text = (ROOT / "tests/valetudo/fixtures" / f"{name}.response.txt").read_text()
    head, body = text.split("\n\n", 1)
    lines = head.split("\n")
    status = lines[0].split(" ")[1]
    return (status + "\n" + "".join(l + "\n" for l in lines[1:]) + "\n" + body).encode()


MAP = (ROOT / "tests/valetudo/fixtures/map-trimmed.json").read_text()
put("valetudo_client", "recorded", RS.join([
    fixture("robot"), fixture("state-attributes-cleaning"), b"200\n\n" + MAP.encode(),
    fixture("zonecleaning-properties"), fixture("zonecleaning-clean"),
    fixture("basiccontrol-home"), fixture("locate"),
    # /api/v2/events in ValetudoEvent's shape (not recorded: the mock's own are at its start).
    b'200\n\n[{"__class":"DustBinFullValetudoEvent","metaData":{},'
    b'"id":"6f1c2a4e-0d7b-4c55-9a0e-3b8f1f2d9c10","timestamp":"2026-12-19T06:00:00.000Z",'
    b'"processed":false}]',
    b'200\n\n{"__class":"DustBinFullValetudoEvent","processed":true}',
    fixture("state-attributes-docked")]))
put("valetudo_client", "refusals", RS.join([
    fixture("auth-robot-wrong-credentials"), fixture("unknown-capability"),
    fixture("basiccontrol-malformed-json"), fixture("zonecleaning-missing-pD"),
    fixture("state-attributes-paused"), fixture("basiccontrol-invalid-action"),
    fixture("state-attributes-returning")]))

# Valetudo's state stream as a real robot sends it (keep-alives, then pushed attributes),
# cut in the middle of a CRLF and of a JSON value.
def attributes_event(name):
    body = fixture(name).split(b"\n\n", 1)[1].replace(b"\n", b"")
    return b"event: StateAttributesUpdated\r\ndata: " + body + b"\r\n\r\n"


put("valetudo_sse", "pushes", b": sse-keep-alive\r" + RS + b"\n" +
    attributes_event("state-attributes-cleaning")[:60] + RS +
    attributes_event("state-attributes-cleaning")[60:] + b": sse-keep-alive\r\n" +
    attributes_event("state-attributes-docked"))

