#!/usr/bin/env python3
"""Dump a rosbag2 bag in airfar's canonical JSON Lines form, using rosbags.

Usage: python tools/rosbags_dump.py BAG_DIR

This is the independent reference implementation that airfar's Rust reader
is compared against, so it deliberately goes through rosbags' high-level
AnyReader: the message definitions embedded in the bag's MCAP schemas are
parsed (and their RIHS01 hashes verified) instead of trusting a built-in
typestore. ROS 2 Humble definitions are only the fallback for bags that
carry no definitions at all.

For MCAP storage each file is additionally opened with the official `mcap`
package to check the structure airfar relies on (summary, statistics, chunk
indexes, per-channel QoS metadata), so a fixture that only rosbags can read
is caught here rather than in a confusing Rust test failure.

Exit codes: 0 ok, 1 an MCAP check failed or a PointCloud2 buffer is
inconsistent with its layout, 2 the path is not a rosbag2 bag or rosbags
raised while opening it or deserializing one of our messages.
"""

from __future__ import annotations

import io
import json
import math
import struct
import sys
from pathlib import Path, PurePath

from ruamel.yaml import YAML

# rosbags and mcap live in the tools venv; import failures should surface as
# a plain traceback, since they mean the environment is wrong, not the bag.
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore


class NotABagError(Exception):
    """The path is not a readable rosbag2 bag (exit 2)."""


class CheckError(Exception):
    """The bag is readable but violates an expectation (exit 1)."""


# sensor_msgs/msg/PointField datatype constants -> struct format characters.
POINTFIELD_FORMATS = {
    1: 'b',  # INT8
    2: 'B',  # UINT8
    3: 'h',  # INT16
    4: 'H',  # UINT16
    5: 'i',  # INT32
    6: 'I',  # UINT32
    7: 'f',  # FLOAT32
    8: 'd',  # FLOAT64
}


def one_line(err: BaseException) -> str:
    """Squash an exception to a single line; rosbags errors often embed whole msg files."""
    text = ' '.join(str(err).split())
    if len(text) > 200:
        text = text[:197] + '...'
    return f'{type(err).__name__}: {text}'


# --- canonical conversion ------------------------------------------------------


def header(h) -> dict:
    # Integer nanoseconds keep the comparison exact; negative sec is valid in
    # builtin_interfaces/Time and must survive the conversion.
    return {'stamp_ns': int(h.stamp.sec) * 1_000_000_000 + int(h.stamp.nanosec),
            'frame_id': str(h.frame_id)}


def vec3(v) -> dict:
    return {'x': float(v.x), 'y': float(v.y), 'z': float(v.z)}


def quat(q) -> dict:
    return {'x': float(q.x), 'y': float(q.y), 'z': float(q.z), 'w': float(q.w)}


def pose(p) -> dict:
    return {'position': vec3(p.position), 'orientation': quat(p.orientation)}


def cloud_points(msg) -> tuple[list[list[float]], int]:
    """Extract finite (x, y, z) triples in row-major order, and the count of dropped ones.

    Offsets are computed from row_step and point_step rather than assuming a
    packed buffer, because organized clouds may pad each row.
    """
    by_name = {f.name: f for f in msg.fields}
    if not all(axis in by_name for axis in ('x', 'y', 'z')):
        # Without all three coordinates there is nothing to report as a point.
        return [], 0

    order = '>' if msg.is_bigendian else '<'
    readers = []
    for axis in ('x', 'y', 'z'):
        field = by_name[axis]
        fmt = POINTFIELD_FORMATS.get(int(field.datatype))
        if fmt is None:
            raise CheckError(f'PointCloud2 field {axis!r} has unknown datatype {field.datatype}')
        readers.append((struct.Struct(order + fmt), int(field.offset)))

    data = bytes(msg.data)
    points: list[list[float]] = []
    dropped = 0
    for row in range(int(msg.height)):
        for col in range(int(msg.width)):
            base = row * int(msg.row_step) + col * int(msg.point_step)
            try:
                xyz = [float(s.unpack_from(data, base + off)[0]) for s, off in readers]
            except struct.error:
                raise CheckError(
                    f'PointCloud2 data too short ({len(data)} bytes) for point row={row} col={col}'
                ) from None
            if all(math.isfinite(v) for v in xyz):
                points.append(xyz)
            else:
                dropped += 1
    return points, dropped


def convert_pointcloud2(msg) -> dict:
    points, dropped = cloud_points(msg)
    return {
        'header': header(msg.header),
        'height': int(msg.height),
        'width': int(msg.width),
        'fields': [
            {'name': str(f.name), 'offset': int(f.offset),
             'datatype': int(f.datatype), 'count': int(f.count)}
            for f in msg.fields
        ],
        'is_bigendian': bool(msg.is_bigendian),
        'point_step': int(msg.point_step),
        'row_step': int(msg.row_step),
        'is_dense': bool(msg.is_dense),
        'points': points,
        'dropped': dropped,
    }


def convert_odometry(msg) -> dict:
    return {
        'header': header(msg.header),
        'child_frame_id': str(msg.child_frame_id),
        'pose': pose(msg.pose.pose),
        'twist': {'linear': vec3(msg.twist.twist.linear), 'angular': vec3(msg.twist.twist.angular)},
    }


def convert_point_stamped(msg) -> dict:
    return {'header': header(msg.header), 'point': vec3(msg.point)}


def convert_pose_stamped(msg) -> dict:
    return {'header': header(msg.header), 'pose': pose(msg.pose)}


def convert_tf(msg) -> dict:
    return {
        'transforms': [
            {
                'header': header(t.header),
                'child_frame_id': str(t.child_frame_id),
                'translation': vec3(t.transform.translation),
                'rotation': quat(t.transform.rotation),
            }
            for t in msg.transforms
        ],
    }


CONVERTERS = {
    'sensor_msgs/msg/PointCloud2': convert_pointcloud2,
    'nav_msgs/msg/Odometry': convert_odometry,
    'geometry_msgs/msg/PointStamped': convert_point_stamped,
    'geometry_msgs/msg/PoseStamped': convert_pose_stamped,
    'tf2_msgs/msg/TFMessage': convert_tf,
}


# --- MCAP structure checks -----------------------------------------------------


def read_metadata(bag: Path) -> dict:
    """Load metadata.yaml ourselves: rosbags keeps the storage file list private."""
    try:
        doc = YAML(typ='safe').load((bag / 'metadata.yaml').read_text())
        info = doc['rosbag2_bagfile_information']
        return {
            'storage_identifier': str(info['storage_identifier']),
            'files': [bag / PurePath(p).name for p in info['relative_file_paths']],
        }
    except Exception as err:  # any malformed metadata means "not a bag" to us
        raise NotABagError(f'{bag}: bad metadata.yaml ({one_line(err)})') from None


def open_mcap_bytes(path: Path):
    """Return a seekable stream of MCAP bytes, undoing rosbag2 file-level zstd if used."""
    if path.suffix == '.mcap':
        return path.open('rb')
    if path.name.endswith('.mcap.zstd'):
        import zstandard  # only needed for file-compressed bags

        with path.open('rb') as raw:
            return io.BytesIO(zstandard.ZstdDecompressor().stream_reader(raw).read())
    raise CheckError(f'{path.name}: storage is mcap but file is not .mcap')


def check_mcap_files(files: list[Path]) -> dict[str, int]:
    """Validate each MCAP file; return topic -> channel id where all files agree on it."""
    topic_ids: dict[str, set[int]] = {}
    for path in files:
        try:
            check_mcap_file(path, topic_ids)
        except CheckError:
            raise
        except Exception as err:  # truncated or corrupt files raise from deep in mcap
            raise CheckError(f'{path.name}: mcap cannot read file ({one_line(err)})') from None
    return {topic: next(iter(ids)) for topic, ids in topic_ids.items() if len(ids) == 1}


def check_mcap_file(path: Path, topic_ids: dict[str, set[int]]) -> None:
    """Check one MCAP file, recording each topic's channel id into topic_ids."""
    with open_mcap_bytes(path) as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        if summary is None:
            raise CheckError(f'{path.name}: MCAP has no summary section')
        if summary.statistics is None:
            raise CheckError(f'{path.name}: MCAP summary has no statistics record')
        if not summary.chunk_indexes:
            raise CheckError(f'{path.name}: MCAP summary has no chunk indexes')
        for channel in summary.channels.values():
            if 'offered_qos_profiles' not in channel.metadata:
                raise CheckError(
                    f'{path.name}: channel {channel.id} ({channel.topic}) '
                    'lacks offered_qos_profiles metadata'
                )
            topic_ids.setdefault(channel.topic, set()).add(channel.id)
        iterated = sum(1 for _ in reader.iter_messages())
        if iterated != summary.statistics.message_count:
            raise CheckError(
                f'{path.name}: statistics message_count {summary.statistics.message_count} '
                f'!= {iterated} messages iterated'
            )


# --- driver --------------------------------------------------------------------


def dump_bag(bag: Path | str) -> list[str]:
    """Return the canonical JSON lines for a bag (no trailing newlines).

    Raises NotABagError or CheckError; the caller decides how to report them.
    """
    bag = Path(bag)
    if not bag.is_dir() or not (bag / 'metadata.yaml').is_file():
        raise NotABagError(f'{bag}: not a rosbag2 directory (no metadata.yaml)')
    meta = read_metadata(bag)

    channel_ids: dict[str, int] = {}
    if meta['storage_identifier'] == 'mcap':
        channel_ids = check_mcap_files(meta['files'])

    entries = []
    try:
        with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
            for seq, (conn, log_time, raw) in enumerate(reader.messages()):
                convert = CONVERTERS.get(conn.msgtype)
                if convert is None:
                    # Skip without deserializing: foreign types may not even be decodable.
                    continue
                msg = reader.deserialize(raw, conn.msgtype)
                # The tie-break must match the Rust side, which sees MCAP channel
                # ids; rosbags numbers connections by metadata.yaml order instead,
                # which differs for bags recorded by ROS. Fall back to the
                # connection id when the MCAP id is unknown or ambiguous.
                tie = channel_ids.get(conn.topic, conn.id)
                entries.append(((log_time, tie, seq), {
                    'topic': conn.topic,
                    'log_time_ns': int(log_time),
                    'type': conn.msgtype,
                    'msg': convert(msg),
                }))
    except (NotABagError, CheckError):
        raise
    except Exception as err:  # rosbags raises many unrelated types for unreadable bags
        raise NotABagError(f'{bag}: rosbags cannot read bag ({one_line(err)})') from None

    # AnyReader orders by timestamp only (then storage order); replay order is
    # defined with the channel id as secondary key, so sort explicitly.
    entries.sort(key=lambda e: e[0])
    return [json.dumps(obj, sort_keys=False) for _, obj in entries]


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(f'usage: {argv[0]} BAG_DIR', file=sys.stderr)
        return 2
    try:
        lines = dump_bag(argv[1])
    except NotABagError as err:
        print(f'rosbags_dump: {err}', file=sys.stderr)
        return 2
    except CheckError as err:
        print(f'rosbags_dump: {argv[1]}: {err}', file=sys.stderr)
        return 1
    # Output is produced only after every check passed, so a failing bag
    # never leaves a partial dump behind for a caller that ignores the code.
    out = sys.stdout
    for line in lines:
        out.write(line + '\n')
    out.flush()
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
