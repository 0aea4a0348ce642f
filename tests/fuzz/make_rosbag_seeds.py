#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_rosbag (tests/fuzz/corpus/fuzz_rosbag/): three compact ROS 1
bags (format 2.0) with chunks uncompressed, bz2 and lz4, each under the fuzz stage's 4096-byte
input limit (scripts/test-all.sh -max_len). They hold what tests/io/data/make_bags.py's bags hold,
only 3 poses long, with empty message definitions and an unpadded bag header record (rosbag pads
it to 4 KiB; the reader needs neither). Needs the system python3 with python3-rosbag (roslz4).
Run from the repository root: /usr/bin/python3 tests/fuzz/make_rosbag_seeds.py
"""
import bz2
import os
import struct

import roslz4

OUT = os.path.join("tests", "fuzz", "corpus", "fuzz_rosbag")
COUNT = 3
POSE_MD5 = "d3812c3cbc69362b77dc0b19b345f8f5"
TF_MD5 = "94810edda583a504dfda3829e70d7eec"
CONNECTIONS = [(0, "/tf_static", "tf2_msgs/TFMessage", TF_MD5),
               (1, "/tf", "tf2_msgs/TFMessage", TF_MD5),
               (2, "/camera/pose", "geometry_msgs/PoseStamped", POSE_MD5)]


def fields(**kw):
    out = b""
    for name, value in kw.items():
        f = name.encode() + b"=" + value
        out += struct.pack("<I", len(f)) + f
    return out


def record(header, data):
    return struct.pack("<I", len(header)) + header + struct.pack("<I", len(data)) + data


def string(s):
    return struct.pack("<I", len(s)) + s.encode()


def header(secs, frame):
    return struct.pack("<III", 0, secs, 7) + string(frame)


def transform(secs, parent, child, z):
    return header(secs, parent) + string(child) + struct.pack("<7d", 0, 0, z, 0, 0, 0, 1)


def connection(conn, topic, msg_type, md5):
    return record(fields(op=b"\x07", conn=struct.pack("<I", conn), topic=topic.encode()),
                  fields(topic=topic.encode(), type=msg_type.encode(), md5sum=md5.encode(),
                         message_definition=b""))


def message(conn, secs, data):
    return record(fields(op=b"\x02", conn=struct.pack("<I", conn),
                         time=struct.pack("<II", secs, 7)), data)


def chunk_contents():
    """The chunk's records, and per connection its messages' (secs, offset in the chunk)."""
    out = b"".join(connection(*c) for c in CONNECTIONS)
    entries = {c[0]: [] for c in CONNECTIONS}

    def add(conn, secs, data):
        nonlocal out
        entries[conn].append((secs, len(out)))
        out += message(conn, secs, data)

    add(0, 100, struct.pack("<I", 1) + transform(100, "flange", "tool0", 0.5))
    for k in range(COUNT):
        add(1, 100 + k, struct.pack("<I", 1) + transform(100 + k, "base_link", "flange", k / 10))
        add(2, 100 + k, header(100 + k, "world") + struct.pack("<7d", k / 10, 0, 0, 0, 0, 0, 1))
    return out, entries


def index_data(entries):
    """The index data records (op 4) that follow a chunk: python3-rosbag needs them."""
    return b"".join(record(fields(op=b"\x04", ver=struct.pack("<I", 1), conn=struct.pack("<I", conn),
                                  count=struct.pack("<I", len(e))),
                           b"".join(struct.pack("<III", secs, 7, off) for secs, off in e))
                    for conn, e in entries.items())


def bag(compression):
    plain, entries = chunk_contents()
    packed = {"none": plain, "bz2": bz2.compress(plain), "lz4": roslz4.compress(plain)}[compression]
    chunk = record(fields(op=b"\x05", compression=compression.encode(),
                          size=struct.pack("<I", len(plain))), packed)
    bag_header_bytes = len(record(fields(op=b"\x03", index_pos=b"\0" * 8, conn_count=b"\0" * 4,
                                         chunk_count=b"\0" * 4), b""))
    chunk_pos = 13 + bag_header_bytes
    chunk += index_data(entries)
    index_pos = chunk_pos + len(chunk)
    counts = {0: 1, 1: COUNT, 2: COUNT}
    info = record(fields(op=b"\x06", ver=struct.pack("<I", 1), chunk_pos=struct.pack("<Q", chunk_pos),
                         start_time=struct.pack("<II", 100, 7),
                         end_time=struct.pack("<II", 100 + COUNT - 1, 7),
                         count=struct.pack("<I", len(counts))),
                  b"".join(struct.pack("<II", c, n) for c, n in counts.items()))
    head = record(fields(op=b"\x03", index_pos=struct.pack("<Q", index_pos),
                         conn_count=struct.pack("<I", len(CONNECTIONS)),
                         chunk_count=struct.pack("<I", 1)), b"")
    return b"#ROSBAG V2.0\n" + head + chunk + b"".join(connection(*c) for c in CONNECTIONS) + info


os.makedirs(OUT, exist_ok=True)
for c in ("none", "bz2", "lz4"):
    data = bag(c)
    assert len(data) <= 4096, (c, len(data))
    with open(os.path.join(OUT, "compact_%s.bag" % c), "wb") as f:
        f.write(data)
