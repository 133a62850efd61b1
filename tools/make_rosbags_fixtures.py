#!/usr/bin/env python3
"""Write small rosbag2 (MCAP) fixture bags with rosbags, plus their expected dumps.

Usage: python tools/make_rosbags_fixtures.py [OUT_DIR]
       (default OUT_DIR: tests/fixtures/rosbags under the repo root)

The bags come from a second, independent writer (rosbags) so airfar's reader
is tested against files it did not produce itself. Every bag gets an
`expected.jsonl` produced by tools/rosbags_dump.py, i.e. by rosbags' own
reader, so the expectations are not hand-written either.

All values are fixed; re-running must reproduce byte-identical files. Each
bag folder is deleted and recreated because rosbags' Writer refuses to
write into an existing path.
"""

from __future__ import annotations

import shutil
import struct
import sys
from pathlib import Path

import numpy as np
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

# Share the dump logic with tools/rosbags_dump.py by importing it from this
# directory (tools/ is not a package). Skip writing tools/__pycache__, which
# would otherwise appear in the working tree on every run.
sys.dont_write_bytecode = True
sys.path.insert(0, str(Path(__file__).resolve().parent))
import rosbags_dump  # noqa: E402

REPO_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_OUT = REPO_ROOT / 'tests' / 'fixtures' / 'rosbags'

TS = get_typestore(Stores.ROS2_HUMBLE)
T = TS.types  # message classes, keyed by full type name

# An arbitrary fixed epoch (2023-11-14T22:13:20Z) so log times look realistic.
T0 = 1_700_000_000_000_000_000
MS = 1_000_000

FLOAT32, FLOAT64 = 7, 8
INT8, UINT8, INT16, UINT16, INT32, UINT32 = 1, 2, 3, 4, 5, 6
STRUCT_CHAR = {INT8: 'b', UINT8: 'B', INT16: 'h', UINT16: 'H',
               INT32: 'i', UINT32: 'I', FLOAT32: 'f', FLOAT64: 'd'}

# What `ros2 bag record` stores as the offered QoS: history/depth unknown,
# "infinite" durations as the RMW reports them. Two variants so readers can't
# get away with assuming every topic has the same profile.
INFINITE = QosTime(9223372036, 854775807)


def qos(reliability: QosReliability, durability: QosDurability) -> list[Qos]:
    return [Qos(QosHistory.UNKNOWN, 0, reliability, durability, INFINITE, INFINITE,
                QosLiveliness.AUTOMATIC, INFINITE, False)]


QOS_RELIABLE = qos(QosReliability.RELIABLE, QosDurability.VOLATILE)
QOS_SENSOR = qos(QosReliability.BEST_EFFORT, QosDurability.VOLATILE)


# --- message builders ----------------------------------------------------------


def header(stamp_ns: int, frame_id: str):
    # divmod floors, so negative stamps get a negative sec and a valid
    # nanosec in [0, 1e9), which is how builtin_interfaces/Time encodes them.
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    return T['std_msgs/msg/Header'](
        stamp=T['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec), frame_id=frame_id)


def point(x, y, z):
    return T['geometry_msgs/msg/Point'](x=x, y=y, z=z)


def vector(x, y, z):
    return T['geometry_msgs/msg/Vector3'](x=x, y=y, z=z)


def quaternion(x, y, z, w):
    return T['geometry_msgs/msg/Quaternion'](x=x, y=y, z=z, w=w)


def pose(position, orientation):
    return T['geometry_msgs/msg/Pose'](position=point(*position),
                                       orientation=quaternion(*orientation))


def cloud(stamp_ns, fields, point_step, rows, *, row_step=None, bigendian=False,
          pad=0x00, is_dense=True, frame_id='map'):
    """Pack a PointCloud2 from rows of per-field value tuples.

    `fields` is a list of (name, offset, datatype). Bytes not covered by a
    field are filled with `pad`, so readers that ignore offsets or row_step
    read garbage instead of accidentally-correct zeros.
    """
    height = len(rows)
    width = len(rows[0]) if rows else 0
    if row_step is None:
        row_step = width * point_step
    data = bytearray([pad]) * (height * row_step)
    order = '>' if bigendian else '<'
    for r, row in enumerate(rows):
        for c, values in enumerate(row):
            base = r * row_step + c * point_step
            for (_, offset, datatype), value in zip(fields, values, strict=True):
                struct.pack_into(order + STRUCT_CHAR[datatype], data, base + offset, value)
    return T['sensor_msgs/msg/PointCloud2'](
        header=header(stamp_ns, frame_id),
        height=height,
        width=width,
        fields=[T['sensor_msgs/msg/PointField'](name=n, offset=o, datatype=d, count=1)
                for n, o, d in fields],
        is_bigendian=bigendian,
        point_step=point_step,
        row_step=row_step,
        data=np.frombuffer(bytes(data), dtype=np.uint8),
        is_dense=is_dense,
    )


XYZI_F32 = [('x', 0, FLOAT32), ('y', 4, FLOAT32), ('z', 8, FLOAT32), ('intensity', 12, FLOAT32)]


def odometry(stamp_ns, i):
    # Values vary per index so a reader that mixes up messages is caught.
    covariance = np.diag(np.full(6, 0.01 * (i + 1))).reshape(36)
    return T['nav_msgs/msg/Odometry'](
        header=header(stamp_ns, 'map'),
        child_frame_id='sensor',
        pose=T['geometry_msgs/msg/PoseWithCovariance'](
            pose=pose((1.5 * i, -0.25 * i, 0.75), (0.0, 0.0, 0.1 * i, (1 - (0.1 * i) ** 2) ** 0.5)),
            covariance=covariance),
        twist=T['geometry_msgs/msg/TwistWithCovariance'](
            twist=T['geometry_msgs/msg/Twist'](linear=vector(1.5, -0.25 + 0.05 * i, 0.0),
                                               angular=vector(0.0, -0.01 * i, 0.2)),
            covariance=covariance),
    )


def point_stamped(stamp_ns, xyz, frame_id='map'):
    return T['geometry_msgs/msg/PointStamped'](header=header(stamp_ns, frame_id), point=point(*xyz))


def pose_stamped(stamp_ns, position, orientation):
    return T['geometry_msgs/msg/PoseStamped'](header=header(stamp_ns, 'map'),
                                              pose=pose(position, orientation))


def tf_message(transforms):
    """transforms: list of (stamp_ns, parent, child, translation, rotation)."""
    return T['tf2_msgs/msg/TFMessage'](transforms=[
        T['geometry_msgs/msg/TransformStamped'](
            header=header(stamp, parent),
            child_frame_id=child,
            transform=T['geometry_msgs/msg/Transform'](translation=vector(*trans),
                                                       rotation=quaternion(*rot)),
        )
        for stamp, parent, child, trans, rot in transforms
    ])


# --- clouds for v9_all_types -----------------------------------------------------

NAN, INF = float('nan'), float('inf')


def cloud_dense(stamp):
    # 50 packed float32 points; 0.1-multiples are not exact in float32, which
    # checks that both sides widen float32 -> float64 the same way.
    pts = [(0.1 * i, -0.05 * i, 0.5 + 0.25 * (i % 5), float(i)) for i in range(50)]
    return cloud(stamp, XYZI_F32, 16, [pts])


def cloud_nonfinite(stamp):
    # 4 points dropped (indices 2, 5, 7, 8); index 4 has a NaN intensity only
    # and must be kept, since only x/y/z decide.
    pts = [(float(i), 2.0 * i, -1.0, 10.0) for i in range(10)]
    pts[2] = (NAN, 4.0, -1.0, 10.0)
    pts[4] = (4.0, 8.0, -1.0, NAN)
    pts[5] = (5.0, INF, -1.0, 10.0)
    pts[7] = (7.0, 14.0, -INF, 10.0)
    pts[8] = (NAN, NAN, NAN, NAN)
    return cloud(stamp, XYZI_F32, 16, [pts], is_dense=False)


def cloud_float64(stamp):
    # 4 bytes of padding after intensity (point_step 32); one NaN-z point.
    fields = [('x', 0, FLOAT64), ('y', 8, FLOAT64), ('z', 16, FLOAT64), ('intensity', 24, FLOAT32)]
    pts = [(1e-3 * i + 100.0, -2.0 * i, 1.0 / 3.0 + i, 0.5 * i) for i in range(8)]
    pts[6] = (106.0, -12.0, NAN, 3.0)
    return cloud(stamp, fields, 32, [pts], pad=0xEE, is_dense=False)


def cloud_organized(stamp):
    # 3 x 4 with 8 bytes of row padding (row_step 72 > 4 * 16). 0xFF padding
    # decodes as NaN, so a reader ignoring row_step drops or shifts points.
    rows = [[(float(c), float(r), 0.5 * (r + c), float(r * 4 + c)) for c in range(4)]
            for r in range(3)]
    return cloud(stamp, XYZI_F32, 16, rows, row_step=72, pad=0xFF)


def cloud_mixed_types(stamp):
    # Fields out of order, integer coordinate types and an unaligned
    # point_step of 13: readers must honour name, offset and datatype.
    fields = [('intensity', 0, UINT16), ('z', 2, INT16), ('y', 4, INT32),
              ('x', 8, FLOAT32), ('ring', 12, UINT8)]
    pts = [(1000 + i, -3 * i, 70000 * (i - 2), 0.25 * i, i % 4) for i in range(5)]
    return cloud(stamp, fields, 13, [pts])


def cloud_bigendian(stamp):
    pts = [(1.25 * i, -0.5 * i, 3.0 + i, 7.0) for i in range(6)]
    return cloud(stamp, XYZI_F32, 16, [pts], bigendian=True)


def cloud_empty(stamp):
    return cloud(stamp, XYZI_F32, 16, [[]])


# --- bags ----------------------------------------------------------------------


def to_cdr(msg, little_endian=True):
    # Pass endianness explicitly: rosbags defaults to the host byte order,
    # which would make the fixtures depend on the machine generating them.
    return bytes(TS.serialize_cdr(msg, msg.__msgtype__, little_endian=little_endian))


def write_bag(path: Path, version: int, topics, writes, little_endian=True) -> int:
    """Write one bag; `topics` is [(topic, type, qos)], `writes` is [(topic, log_ns, msg)].

    Messages are written in list order, which is intentionally not always
    log-time order. Returns the number of messages written.
    """
    if path.exists():
        shutil.rmtree(path)
    writer = Writer(path, version=version, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    try:
        conns = {topic: writer.add_connection(topic, msgtype, typestore=TS,
                                              offered_qos_profiles=profiles)
                 for topic, msgtype, profiles in topics}
        for topic, log_ns, msg in writes:
            writer.write(conns[topic], log_ns, to_cdr(msg, little_endian))
    except BaseException:
        writer.abort()
        raise
    writer.close()
    return len(writes)


def v9_all_types(path: Path) -> int:
    topics = [
        ('/registered_scan', 'sensor_msgs/msg/PointCloud2', QOS_SENSOR),
        ('/state_estimation', 'nav_msgs/msg/Odometry', QOS_RELIABLE),
        ('/goal_point', 'geometry_msgs/msg/PointStamped', QOS_RELIABLE),
        ('/pose', 'geometry_msgs/msg/PoseStamped', QOS_RELIABLE),
        ('/tf', 'tf2_msgs/msg/TFMessage', QOS_RELIABLE),
    ]

    def at(ms):
        return T0 + ms * MS

    def stamp(ms):
        # Header stamps lag log time by 5 ms so the two can't be confused.
        return at(ms) - 5 * MS

    tf_two = tf_message([
        (stamp(0), 'map', 'odom', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)),
        (stamp(0), 'odom', 'sensor', (0.2, 0.0, 0.55), (0.0, 0.0, 0.38268343236508984,
                                                        0.9238795325112867)),
    ])
    tf_one = tf_message([
        (stamp(500), 'odom', 'sensor', (7.5, -1.25, 0.55), (0.0, 0.0, 0.0, 1.0)),
    ])
    writes = [
        # Same log time as the odometry below but written first on a higher
        # channel id: replay order must put /state_estimation (id 2) first.
        ('/tf', at(0), tf_two),
        ('/state_estimation', at(0), odometry(stamp(0), 0)),
        ('/registered_scan', at(50), cloud_dense(stamp(50))),
        ('/state_estimation', at(100), odometry(stamp(100), 1)),
        ('/registered_scan', at(150), cloud_nonfinite(stamp(150))),
        ('/state_estimation', at(200), odometry(stamp(200), 2)),
        # Negative header stamp: -0.5 s encodes as sec=-1, nanosec=500000000.
        ('/goal_point', at(250), point_stamped(-500 * MS, (10.0, -2.5, 0.0))),
        # Out of order: 400 ms written before 300 ms.
        ('/state_estimation', at(400), odometry(stamp(400), 4)),
        ('/state_estimation', at(300), odometry(stamp(300), 3)),
        ('/registered_scan', at(320), cloud_float64(stamp(320))),
        ('/pose', at(350), pose_stamped(stamp(350), (4.5, -0.75, 0.0),
                                        (0.0, 0.0, 0.7071067811865476, 0.7071067811865476))),
        # Two clouds at the same log time on the same topic: appearance order.
        ('/registered_scan', at(380), cloud_organized(stamp(380))),
        ('/registered_scan', at(380), cloud_mixed_types(stamp(380))),
        ('/registered_scan', at(450), cloud_bigendian(stamp(450))),
        # Another cross-topic tie written against channel-id order (/tf is 5, /goal_point 3).
        ('/tf', at(500), tf_one),
        ('/goal_point', at(500), point_stamped(stamp(500), (12.0, 3.0, 0.5))),
        ('/registered_scan', at(550), cloud_empty(stamp(550))),
        ('/state_estimation', at(600), odometry(stamp(600), 5)),
    ]
    return write_bag(path, 9, topics, writes)


def v8_basic(path: Path) -> int:
    t1 = T0 + 3_600_000 * MS  # an hour later than the v9 bag, for variety
    topics = [
        ('/state_estimation', 'nav_msgs/msg/Odometry', QOS_RELIABLE),
        ('/goal_point', 'geometry_msgs/msg/PointStamped', QOS_RELIABLE),
        ('/registered_scan', 'sensor_msgs/msg/PointCloud2', QOS_SENSOR),
    ]
    writes = [
        ('/state_estimation', t1, odometry(t1, 1)),
        ('/goal_point', t1 + 10 * MS, point_stamped(t1, (1.0, 2.0, 3.0))),
        ('/registered_scan', t1 + 50 * MS, cloud_dense(t1 + 50 * MS)),
        ('/state_estimation', t1 + 100 * MS, odometry(t1 + 100 * MS, 2)),
        ('/goal_point', t1 + 110 * MS, point_stamped(t1 + 100 * MS, (-1.0, -2.0, 0.25))),
    ]
    return write_bag(path, 8, topics, writes)


def big_endian_cdr(path: Path) -> int:
    t2 = T0 + 7_200_000 * MS
    topics = [
        ('/goal_point', 'geometry_msgs/msg/PointStamped', QOS_RELIABLE),
        ('/state_estimation', 'nav_msgs/msg/Odometry', QOS_RELIABLE),
    ]
    writes = [
        ('/goal_point', t2, point_stamped(t2, (0.125, -8.5, 2.0), frame_id='odom')),
        ('/state_estimation', t2 + 20 * MS, odometry(t2 + 20 * MS, 3)),
    ]
    return write_bag(path, 9, topics, writes, little_endian=False)


BAGS = {
    'v9_all_types': v9_all_types,
    'v8_basic': v8_basic,
    'big_endian_cdr': big_endian_cdr,
}


def main(argv: list[str]) -> int:
    out = Path(argv[1]) if len(argv) > 1 else DEFAULT_OUT
    out.mkdir(parents=True, exist_ok=True)
    for name, build in BAGS.items():
        bag = out / name
        written = build(bag)
        lines = rosbags_dump.dump_bag(bag)
        # Every fixture message is of a dumped type, so a shortfall means
        # rosbags skipped or lost something and the expectation is unusable.
        if len(lines) != written:
            print(f'{name}: wrote {written} messages but dump has {len(lines)}', file=sys.stderr)
            return 1
        (bag / 'expected.jsonl').write_text(''.join(line + '\n' for line in lines))
        print(f'{bag}: {written} messages')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
