"""Decode every message of a run's outputs.mcap with mcap-ros2-support, the decoder Foxglove's
Python tooling uses, and print what it found as one JSON object: per topic the schema, the
message count, the frame ids, the poses of Path messages and the points of MarkerArray ones."""

import json
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def main(path):
    topics = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            t = topics.setdefault(
                channel.topic,
                {"schema": schema.name, "encoding": schema.encoding, "messages": 0,
                 "frame_ids": [], "poses": 0, "markers": 0, "points": 0},
            )
            t["messages"] += 1
            headers = [decoded.header] if hasattr(decoded, "header") else [
                m.header for m in getattr(decoded, "markers", [])]
            for h in headers:
                if h.frame_id not in t["frame_ids"]:
                    t["frame_ids"].append(h.frame_id)
            if hasattr(decoded, "poses"):
                t["poses"] += len(decoded.poses)
            if hasattr(decoded, "markers"):
                t["markers"] += len(decoded.markers)
                t["points"] += sum(len(m.points) for m in decoded.markers)
    print(json.dumps(topics, sort_keys=True))


if __name__ == "__main__":
    main(sys.argv[1])
