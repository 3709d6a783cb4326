"""Reads a recording of `pile run --record` with two readers pile did not write, Python's
`rosbags` and `mcap`, and checks every message against what pile saw in process.

usage: check_readers.py RECORDING.mcap TRACE.jsonl EXPECTED_DIR

EXPECTED_DIR holds `expected.json` (per observation: size, intrinsics, stamp, camera pose)
and `frame_N_rgb.bin` / `frame_N_depth.bin` (the observation's colour bytes and its depth as
little-endian float32), written by tests/recording_readers.rs from an in-process run of the
same episode. Exits non-zero with a message on the first mismatch; prints one `ok:` line.
"""

import json
import math
import struct
import sys
from collections import Counter
from pathlib import Path

from mcap.reader import make_reader
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from ruamel.yaml import YAML

COLOR = "/head_mount_kinect/rgb/image_rect_color"
DEPTH = "/head_mount_kinect/depth_registered/image_rect"
INFO = "/head_mount_kinect/rgb/camera_info"
POSE = "/pile/camera_pose"
TYPES = {
    COLOR: "sensor_msgs/msg/Image",
    DEPTH: "sensor_msgs/msg/Image",
    INFO: "sensor_msgs/msg/CameraInfo",
    POSE: "geometry_msgs/msg/PoseStamped",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/pile/trace": "std_msgs/msg/String",
    "/pile/markers": "visualization_msgs/msg/MarkerArray",
}


def fail(msg):
    print(f"check_readers: {msg}", file=sys.stderr)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)


def stamp(header):
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def main():
    rec, trace, expected_dir = Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3])
    expected = json.loads((expected_dir / "expected.json").read_text())
    frames = expected["frames"]
    lines = [json.loads(x) for x in trace.read_text().splitlines() if x.strip()]
    store = get_typestore(Stores.ROS2_JAZZY)

    # --- rosbags: every message deserialised with the Jazzy type store ---
    counts = Counter()
    with Reader(rec) as reader:
        topics = {c.topic: c for c in reader.connections}
        check(set(topics) == set(TYPES), f"topics {sorted(topics)}")
        for topic, conn in topics.items():
            check(conn.msgtype == TYPES[topic], f"{topic}: type {conn.msgtype}")
            text, _ = store.generate_msgdef(conn.msgtype, ros_version=2)
            check(conn.msgdef.data == text, f"{topic}: the schema differs from Jazzy's {conn.msgtype}")
            check(conn.ext.serialization_format == "cdr", f"{topic}: not cdr")
            check(len(conn.ext.offered_qos_profiles) == 1, f"{topic}: qos")
        colors, depths, infos, poses, tfs, traces, markers = [], [], [], [], [], [], []
        last = 0
        for conn, t, raw in reader.messages():
            check(t >= last, f"log times go back at {conn.topic}")
            last = t
            msg = store.deserialize_cdr(raw, conn.msgtype)
            counts[conn.topic] += 1
            {COLOR: colors, DEPTH: depths, INFO: infos, POSE: poses, "/tf": tfs,
             "/pile/trace": traces, "/pile/markers": markers}[conn.topic].append((t, msg))

    check(len(colors) == len(frames), f"{len(colors)} colour images, expected {len(frames)}")
    for name, got in [("depth", depths), ("camera info", infos), ("pose", poses), ("tf", tfs)]:
        check(len(got) == len(frames), f"{len(got)} {name} messages, expected {len(frames)}")
    for i, f in enumerate(frames):
        w, h = f["width"], f["height"]
        rgb = (expected_dir / f"frame_{i}_rgb.bin").read_bytes()
        depth = (expected_dir / f"frame_{i}_depth.bin").read_bytes()
        t, c = colors[i]
        check((c.width, c.height, c.encoding, c.step, c.is_bigendian) == (w, h, "rgb8", 3 * w, 0),
              f"frame {i}: colour {c.width}x{c.height} {c.encoding} step {c.step}")
        check(bytes(c.data) == rgb, f"frame {i}: colour bytes differ")
        check(abs(stamp(c.header) - f["stamp"]) < 1e-6, f"frame {i}: colour stamp")
        check(abs(t * 1e-9 - f["time"]) < 1e-6, f"frame {i}: log time {t} vs robot time {f['time']}")
        _, d = depths[i]
        check((d.width, d.height, d.encoding, d.step) == (w, h, "32FC1", 4 * w),
              f"frame {i}: depth {d.width}x{d.height} {d.encoding} step {d.step}")
        check(bytes(d.data) == depth, f"frame {i}: depth bytes differ (NaN kept bit for bit)")
        values = struct.unpack(f"<{w * h}f", bytes(d.data))
        check(any(math.isfinite(v) and v > 0 for v in values), f"frame {i}: no depth")
        _, k = infos[i]
        check((k.width, k.height) == (w, h), f"frame {i}: camera info size")
        check([k.k[0], k.k[4], k.k[2], k.k[5]] == [f["fx"], f["fy"], f["cx"], f["cy"]],
              f"frame {i}: intrinsics {list(k.k)}")
        _, p = poses[i]
        q = p.pose
        got = [q.position.x, q.position.y, q.position.z,
               q.orientation.x, q.orientation.y, q.orientation.z, q.orientation.w]
        check(all(abs(a - b) < 1e-12 for a, b in zip(got, f["pose"])), f"frame {i}: pose {got}")
        _, tf = tfs[i]
        tr = tf.transforms[0]
        check((tr.header.frame_id, tr.child_frame_id) == ("table", c.header.frame_id),
              f"frame {i}: tf {tr.header.frame_id} -> {tr.child_frame_id}")
        check(abs(tr.transform.translation.z - f["pose"][2]) < 1e-12, f"frame {i}: tf")

    check([json.loads(m.data) for _, m in traces] == lines,
          f"/pile/trace ({len(traces)} messages) differs from the JSON-lines trace ({len(lines)})")
    pushes = sum(1 for x in lines if x["event"] == "act" and x["action"] == "push")
    arrows = 0
    for _, m in markers:
        check(m.markers and m.markers[0].action == 3, "a marker array without DELETEALL first")
        arrows += sum(1 for x in m.markers if x.ns == "plan" and x.type == 0)
        for x in m.markers:
            check(x.header.frame_id == "table", "a marker outside the table frame")
    check(arrows == pushes, f"{arrows} push arrows for {pushes} pushes")

    # --- mcap: header, schemas, channels, statistics, metadata, message counts ---
    with open(rec, "rb") as f:
        reader = make_reader(f)
        check(reader.get_header().profile == "ros2", "profile is not ros2")
        summary = reader.get_summary()
        check(summary is not None and summary.statistics is not None, "no summary")
        for schema in summary.schemas.values():
            check(schema.encoding == "ros2msg", f"schema {schema.name}: {schema.encoding}")
        by_topic = {c.topic: c for c in summary.channels.values()}
        check(set(by_topic) == set(TYPES), f"mcap channels {sorted(by_topic)}")
        stats = summary.statistics
        for topic, c in by_topic.items():
            check(c.message_encoding == "cdr", f"{topic}: {c.message_encoding}")
            check(summary.schemas[c.schema_id].name == TYPES[topic], f"{topic}: schema")
            check("offered_qos_profiles" in c.metadata, f"{topic}: no offered_qos_profiles")
            check(stats.channel_message_counts.get(c.id, 0) == counts[topic],
                  f"{topic}: summary says {stats.channel_message_counts.get(c.id)}, read {counts[topic]}")
        check(stats.message_count == sum(counts.values()), "message count")
        meta = [m for m in reader.iter_metadata() if m.name == "rosbag2"]
        check(len(meta) == 1, "no rosbag2 metadata record")
        check(meta[0].metadata.get("ROS_DISTRO") == "jazzy", "ROS_DISTRO")
        info = YAML(typ="safe").load(meta[0].metadata["serialized_metadata"])
        info = info["rosbag2_bagfile_information"]
        check(info["storage_identifier"] == "mcap" and info["version"] == 9, "bag metadata")
        check(info["message_count"] == stats.message_count, "bag metadata message count")
        listed = {t["topic_metadata"]["name"]: t["message_count"]
                  for t in info["topics_with_message_count"]}
        check(listed == dict(counts), f"bag metadata topics {listed}")
        streamed = Counter(ch.topic for _, ch, _ in reader.iter_messages())
        check(streamed == counts, f"mcap streamed {dict(streamed)}")

    print(f"ok: {len(frames)} frames, {sum(counts.values())} messages, {len(traces)} trace events")


if __name__ == "__main__":
    main()
