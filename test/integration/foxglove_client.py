"""A Foxglove WebSocket protocol client written for the tests from the protocol's spec,
with the ``websockets`` package: it subscribes to topics and decodes their CDR messages
with mcap_ros2's decoder and the schemas the server advertised (none of the project's
code). foxglove-sdk servers name the protocol ``foxglove.sdk.v1`` (the same messages as
``foxglove.websocket.v1``, which older servers name); the client offers both."""

from __future__ import annotations

import argparse
import asyncio
import json
import re
import struct
import sys
import time

import websockets
from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory

SUBPROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]
MESSAGE_DATA = 0x01
#: The server's status text when it refuses a subscription to a channel it does not know.
UNKNOWN_CHANNEL = re.compile(r"Unknown channel ID: (\d+)")
RESUBSCRIBE_DELAY = 0.05  # s
RESUBSCRIBE_ATTEMPTS = 3


async def _session(url: str, topics: list[str], seconds: float, connect_timeout: float
                   ) -> dict:
    deadline = time.monotonic() + connect_timeout
    while True:
        try:
            ws = await websockets.connect(url, subprotocols=SUBPROTOCOLS, max_size=None)
            break
        except OSError:
            if time.monotonic() > deadline:
                raise
            await asyncio.sleep(0.2)
    result = {"server_info": None, "channels": {}, "messages": {t: [] for t in topics},
              "receive_times": {t: [] for t in topics}, "events": []}
    decoders, subscribed, requested, retries = {}, {}, {}, {}
    factory = DecoderFactory()
    async with ws:
        result["subprotocol"] = ws.subprotocol
        end = None
        while end is None or time.monotonic() < end:
            try:
                frame = await asyncio.wait_for(ws.recv(), timeout=0.5)
            except TimeoutError:
                continue
            except websockets.ConnectionClosedOK:
                break  # the server closed cleanly (its run ended): keep what came
            if isinstance(frame, str):
                msg = json.loads(frame)
                if msg["op"] == "serverInfo":
                    result["server_info"] = msg
                elif msg["op"] == "unadvertise":
                    result["events"].append(msg)
                elif msg["op"] == "status":
                    result["events"].append(msg)
                    refused = UNKNOWN_CHANNEL.search(msg.get("message", ""))
                    channel_id = int(refused[1]) if refused else None
                    if (channel_id in requested
                            and retries.get(channel_id, 0) < RESUBSCRIBE_ATTEMPTS):
                        # foxglove-sdk 0.30 can advertise a channel before it accepts
                        # subscriptions to it: ask again, a little later.
                        retries[channel_id] = retries.get(channel_id, 0) + 1
                        result["events"].append({"op": "resubscribe", "channel": channel_id})
                        await asyncio.sleep(RESUBSCRIBE_DELAY)
                        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                            {"id": requested[channel_id], "channelId": channel_id}]}))
                elif msg["op"] == "advertise":
                    result["events"].append(
                        {"op": "advertise", "at": time.monotonic(),
                         "channels": [(ch["id"], ch["topic"]) for ch in msg["channels"]]})
                    new = []
                    for ch in msg["channels"]:
                        result["channels"][ch["topic"]] = ch
                        if ch["topic"] in topics and ch["topic"] not in subscribed.values():
                            schema = Schema(id=ch["id"], name=ch["schemaName"],
                                            encoding=ch["schemaEncoding"],
                                            data=ch["schema"].encode())
                            decoders[ch["id"]] = factory.decoder_for(ch["encoding"], schema)
                            subscribed[len(subscribed) + 1] = ch["topic"]
                            requested[ch["id"]] = len(subscribed)
                            new.append({"id": len(subscribed), "channelId": ch["id"]})
                    if new:
                        await ws.send(json.dumps({"op": "subscribe", "subscriptions": new}))
                    if len(subscribed) == len(topics) and end is None:
                        end = time.monotonic() + seconds
                continue
            if frame[0] != MESSAGE_DATA:
                continue
            sub_id, _log_time = struct.unpack_from("<IQ", frame, 1)
            topic = subscribed[sub_id]
            channel_id = result["channels"][topic]["id"]
            result["messages"][topic].append(decoders[channel_id](frame[13:]))
            result["receive_times"][topic].append(time.monotonic())
    return result


def watch(url: str, topics: list[str], seconds: float, connect_timeout: float = 120.0
          ) -> dict:
    """Connect, subscribe to ``topics`` once all are advertised, collect for ``seconds``.

    Returns server_info, channels (topic -> advertised channel), messages (topic ->
    decoded messages), receive_times (topic -> monotonic s) and events (the server's
    status and unadvertise messages, each advertise's (channel id, topic) pairs, and the
    subscriptions asked for again after the server refused them).
    """
    return asyncio.run(_session(url, topics, seconds, connect_timeout))


def summary(result: dict) -> dict:
    """Messages and rate (per wall s) per topic; the span of sim time of /clock if watched."""
    out: dict = {"messages": {}, "rates_per_wall_s": {}}
    for topic, times in result["receive_times"].items():
        out["messages"][topic] = len(times)
        out["rates_per_wall_s"][topic] = (round((len(times) - 1) / (times[-1] - times[0]), 1)
                                          if len(times) > 1 else 0.0)
    clock = result["messages"].get("/clock")
    if clock and len(clock) > 1:
        sim = [m.clock.sec + 1e-9 * m.clock.nanosec for m in clock]
        wall = result["receive_times"]["/clock"]
        out["real_time_factor"] = round((sim[-1] - sim[0]) / (wall[-1] - wall[0]), 3)
    if result["messages"].get("/tf"):
        out["tf_transforms_per_message"] = len(result["messages"]["/tf"][-1].transforms)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description="watch a Foxglove WebSocket server")
    parser.add_argument("url")
    parser.add_argument("--topics", required=True, help="comma separated")
    parser.add_argument("--seconds", type=float, default=5.0)
    args = parser.parse_args()
    print(json.dumps(summary(watch(args.url, args.topics.split(","), args.seconds))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
