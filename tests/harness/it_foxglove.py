#!/usr/bin/env python3
"""Integration test (issue 19): the Foxglove live view.

pilot_node runs in wall mode with `-p foxglove.port:=PORT`. A WebSocket client speaking
the Foxglove protocol (`foxglove.sdk.v1`, the Foxglove SDK's name for the ws-protocol: serverInfo, advertise, subscribe, binary
message data) subscribes to /cockpit/accel, /pilot/inceptors and /diagnostics while the
Cyclone harness publishes accelerations; the samples are decoded with the advertised
ros2msg schemas (mcap-ros2-support's CDR decoder) and must equal what went over DDS.
Run inside netns-run."""
import asyncio
import json
import math
import os
import struct
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(HERE, "cyclonedds-loopback.xml")

import websockets  # noqa: E402
from mcap.records import Schema  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402

from biopilot_harness.cli import wait_matched  # noqa: E402
from biopilot_harness.node_proc import NodeProcess  # noqa: E402
from biopilot_harness.transport_cyclone import CycloneTransport  # noqa: E402

PORT = 18765
TOPICS = ["/cockpit/accel", "/pilot/inceptors", "/diagnostics"]
failures = []


def check(ok, what):
    print(f"  {'ok  ' if ok else 'FAIL'} {what}")
    if not ok:
        failures.append(what)


async def client(sent, stop_publishing):
    factory = DecoderFactory()
    url = f"ws://127.0.0.1:{PORT}"
    for _ in range(100):
        try:
            ws = await websockets.connect(url, subprotocols=["foxglove.sdk.v1"], max_size=None)
            break
        except OSError:
            await asyncio.sleep(0.1)
    else:
        check(False, f"connect to {url}")
        return
    async with ws:
        check(ws.subprotocol == "foxglove.sdk.v1", f"subprotocol {ws.subprotocol}")
        channels, info = {}, None
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and not all(t in {c["topic"] for c in channels.values()} for t in TOPICS):
            m = json.loads(await asyncio.wait_for(ws.recv(), 5))
            if m.get("op") == "serverInfo":
                info = m
            elif m.get("op") == "advertise":
                for c in m["channels"]:
                    channels[c["id"]] = c
        check(info is not None and "biopilot" in info.get("name", ""), f"serverInfo ({info and info.get('name')})")
        by_topic = {c["topic"]: c for c in channels.values()}
        for t in TOPICS:
            c = by_topic.get(t)
            check(c is not None and c["encoding"] == "cdr" and c.get("schemaEncoding") == "ros2msg" and c["schema"],
                  f"advertised {t} as cdr with a ros2msg schema ({c and c['schemaName']})")
        if not all(t in by_topic for t in TOPICS):
            return
        decoders = {}
        subs = []
        for i, t in enumerate(TOPICS):
            c = by_topic[t]
            decoders[i + 1] = (t, factory.decoder_for("cdr", Schema(id=i + 1, name=c["schemaName"],
                                                              encoding="ros2msg", data=c["schema"].encode())))
            subs.append({"id": i + 1, "channelId": c["id"]})
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
        got = {t: [] for t in TOPICS}
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline and (len(got["/pilot/inceptors"]) < 500 or len(got["/cockpit/accel"]) < 200
                                               or not got["/diagnostics"]):
            frame = await asyncio.wait_for(ws.recv(), 5)
            if isinstance(frame, str):
                continue
            op, sub_id, log_time = struct.unpack_from("<BIQ", frame, 0)
            if op != 1 or sub_id not in decoders:
                continue
            topic, dec = decoders[sub_id]
            got[topic].append((log_time, dec(frame[13:])))
        stop_publishing.set()
    acc, outs, diags = got["/cockpit/accel"], got["/pilot/inceptors"], got["/diagnostics"]
    check(len(acc) >= 200, f"{len(acc)} live /cockpit/accel samples decoded")
    check(len(outs) >= 500, f"{len(outs)} live /pilot/inceptors samples decoded")
    check(len(diags) >= 1, f"{len(diags)} live /diagnostics arrays decoded")
    matched = [(m, sent.get(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec)) for _, m in acc]
    ok = bool(matched) and all(v is not None and m.accel.linear.z == v for m, v in matched)
    check(ok, "every live acceleration equals the published one (by stamp)")
    ok = all(math.isfinite(m.collective) and abs(m.collective) <= 0.35 for _, m in outs)
    check(ok and any(m.collective != 0.0 for _, m in outs), "live deflections finite, within limits, not all zero")
    now = time.time_ns()
    check(all(abs(now - t) < 60e9 for t, _ in outs), "log times are wall-clock ns")
    steps = [m.step for _, m in outs]
    check(steps == sorted(steps), "deflections arrive in step order")


def main():
    node = NodeProcess(params={"foxglove.port": PORT})
    t = CycloneTransport()
    sent = {}
    stop = threading.Event()

    def publish():
        k = 0
        while not stop.is_set() and k < 20000:
            stamp = time.time_ns()
            v = 2.0 * math.sin(2 * math.pi * 3.0 * k / 500.0)
            sent[stamp] = v
            t.publish(stamp, [0.0, 0.0, v, 0.0, 0.0, 0.0])
            k += 1
            time.sleep(0.002)

    try:
        if not wait_matched(t, 15):
            print("it_foxglove: node did not match\n" + node.log_text(), file=sys.stderr)
            return 1
        th = threading.Thread(target=publish, daemon=True)
        th.start()
        asyncio.run(client(sent, stop))
        stop.set()
        th.join(5)
    finally:
        t.close()
        code = node.stop()
    check(code == 0, f"node exits 0 ({code})")
    log = node.log_text()
    check("live view on port" in log and "messages sent to clients" in log, "the node reports the live view at shutdown")
    print(f"it_foxglove: {'FAIL ' + ', '.join(failures) if failures else 'ok'}")
    if failures:
        print(log[-3000:], file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
