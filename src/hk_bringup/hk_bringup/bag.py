"""rosbag2 recordings with MCAP storage, written and read without ROS's rosbag2 (not installable here).

A bag is a directory ``bag/`` with ``bag_0.mcap`` (the graph's messages as CDR, schemas as ros2msg: one
serialization format, as rosbag2 requires of a bag; what `ros2 bag`, rosbags and Foxglove read) and
``metadata.yaml`` (rosbag2's index, written when the bag is closed; `ros2 bag reindex` rebuilds it if a run was
killed). The run's 3D scene, in Foxglove's protobuf schemas (hk_view.scene), is a plain MCAP file of its own
(SceneWriter) beside the bag. Chunks are small, so a bag cut short still holds all but its last chunk, and
``read_bag(..., recover=True)`` reads them.
"""
from __future__ import annotations

import time
from pathlib import Path

import yaml
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from hk_common.msg_definitions import definition

BAG_FILE = "bag_0.mcap"


class BagError(ValueError):
    """A bag directory is missing, corrupt or not of this format."""


class BagWriter:
    """Append raw CDR messages of ROS types to a rosbag2 MCAP directory: ``topics`` maps each topic to its type
    name, whose schema is its ros2msg definition (with those of the types it uses)."""

    def __init__(self, directory: Path, topics: dict[str, str]):
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self._file = open(self.directory / BAG_FILE, "wb")
        self._writer = Writer(self._file, chunk_size=64 * 1024, compression=CompressionType.ZSTD)
        self._writer.start(profile="ros2", library="hk_bringup.bag")
        self.channels, self.counts = {}, {}
        schema_ids = {t: self._writer.register_schema(t, "ros2msg", definition(t).encode())
                      for t in sorted(set(topics.values()))}
        self.types = dict(topics)
        for topic, msg_type in topics.items():
            self.channels[topic] = self._writer.register_channel(topic, "cdr", schema_ids[msg_type])
            self.counts[topic] = 0
        self.first_ns = self.last_ns = None

    def write(self, topic: str, data: bytes, log_ns: int | None = None) -> None:
        t = time.time_ns() if log_ns is None else log_ns
        try:
            self._writer.add_message(self.channels[topic], log_time=t, data=data, publish_time=t)
        except OSError as err:                  # a full disk: say which file it hit
            raise OSError(err.errno, err.strerror, str(self.directory / BAG_FILE)) from None
        self.counts[topic] += 1
        self.first_ns = t if self.first_ns is None else self.first_ns
        self.last_ns = t

    @property
    def closed(self) -> bool:
        return self._file.closed

    def close(self) -> None:
        if self.closed:
            return
        try:
            self._writer.finish()
        except OSError as err:
            raise OSError(err.errno, err.strerror, str(self.directory / BAG_FILE)) from None
        finally:
            self._file.close()
        start = self.first_ns or time.time_ns()
        duration = (self.last_ns or start) - start
        total = sum(self.counts.values())
        meta = {"rosbag2_bagfile_information": {
            "version": 9, "storage_identifier": "mcap", "ros_distro": "jazzy",
            "duration": {"nanoseconds": duration}, "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": total, "compression_format": "", "compression_mode": "",
            "relative_file_paths": [BAG_FILE], "custom_data": {},
            "topics_with_message_count": [
                {"topic_metadata": {"name": t, "type": self.types[t], "serialization_format": "cdr",
                                    "offered_qos_profiles": [], "type_description_hash": ""},
                 "message_count": n} for t, n in self.counts.items()],
            "files": [{"path": BAG_FILE, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": total}]}}
        (self.directory / "metadata.yaml").write_text(yaml.safe_dump(meta, sort_keys=False))


class SceneWriter:
    """A plain MCAP file of messages in other schemas than ROS's (the 3D scene: Foxglove's protobuf): ``topics``
    maps each topic to (schema name, schema encoding, schema data); the message encoding is the schema's."""

    def __init__(self, path: Path, topics: dict[str, tuple[str, str, bytes]]):
        self.path = Path(path)
        self._file = open(self.path, "wb")
        self._writer = Writer(self._file, chunk_size=64 * 1024, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library="hk_bringup.bag")
        self.channels = {}
        for topic, (name, encoding, data) in topics.items():
            schema = self._writer.register_schema(name, encoding, data)
            self.channels[topic] = self._writer.register_channel(topic, encoding, schema)

    def write(self, topic: str, data: bytes, log_ns: int) -> None:
        self._writer.add_message(self.channels[topic], log_time=log_ns, data=data, publish_time=log_ns)

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        try:
            self._writer.finish()
        finally:
            self._file.close()


def read_bag(directory: Path, recover: bool = False):
    """Yield (topic, log_time_ns, cdr bytes) of every message; BagError if it is not a readable bag.

    ``recover`` reads a bag that was cut short (its writer killed before it could close it) up to its last whole
    chunk instead of refusing it; a file that is not MCAP at all is refused either way.
    """
    path = Path(directory) / BAG_FILE
    if not path.is_file():
        hint = (f": that is a run directory; its bag is {Path(directory) / 'bag'}"
                if (Path(directory) / "bag" / BAG_FILE).is_file() else "")
        raise BagError(f"{directory}: no {BAG_FILE}{hint}")
    if recover:
        yield from _read_prefix(path)
        return
    try:
        with open(path, "rb") as f:
            for _schema, channel, message in make_reader(f).iter_messages():
                yield channel.topic, message.log_time, message.data
    except Exception as err:   # the mcap reader raises many types for a bad file
        if next(_read_prefix(path), None) is not None:
            raise BagError(f"{path}: truncated MCAP, its writer was killed ({type(err).__name__}); "
                           f"read_bag(..., recover=True) or bag_to_csv.py --recover reads what it holds") from None
        raise BagError(f"{path}: corrupt MCAP: {type(err).__name__}: {err}") from None


def _read_prefix(path: Path, types: dict[str, str] | None = None):
    """The messages of an MCAP file in order, up to where it was cut; BagError if it holds none. ``types``, if
    given, is filled with each topic's type (its schema's name)."""
    schemas, topics, read = {}, {}, 0
    try:
        with open(path, "rb") as f:
            for record in StreamReader(f).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record.name
                elif isinstance(record, Channel):
                    topics[record.id] = record.topic
                    if types is not None:
                        types[record.topic] = schemas.get(record.schema_id, "")
                elif isinstance(record, Message):
                    read += 1
                    yield topics[record.channel_id], record.log_time, record.data
    except Exception as err:   # the cut, or garbage
        if not read:
            raise BagError(f"{path}: corrupt MCAP: {type(err).__name__}: {err}") from None


def recover_bag(directory: Path) -> int | None:
    """Make a bag that was cut short (its writer killed) whole again: its messages up to the last whole chunk
    written into a new bag_0.mcap with its metadata.yaml, what a reader of rosbag2 bags opens; the cut file is
    kept beside it as bag_0.mcap.cut. Return the number of messages kept, or None if the bag was whole already.
    BagError if it holds no message at all."""
    directory = Path(directory)
    path = directory / BAG_FILE
    try:
        for _ in read_bag(directory):
            pass
        if (directory / "metadata.yaml").is_file():
            return None
    except BagError:
        pass
    types: dict[str, str] = {}
    messages = list(_read_prefix(path, types))
    cut = path.with_name(f"{BAG_FILE}.cut")
    path.replace(cut)
    writer = BagWriter(directory, types)
    for topic, log_ns, data in messages:
        writer.write(topic, data, log_ns)
    writer.close()
    return len(messages)


def read_arrays(directory: Path, layouts: dict[str, tuple], recover: bool = False) -> tuple[dict[str, list], int]:
    """The Float64MultiArray topics of a bag named in ``layouts`` (short name -> entry labels) as lists of
    (log_time_ns, data) in recording order, and the number of messages that did not fit their layout (foreign or
    malformed: left out). BagError if the bag is unreadable."""
    from hk_common.cdr import CdrError, decode
    arrays: dict[str, list] = {}
    malformed = 0
    for topic, log_ns, raw in read_bag(directory, recover):
        name = topic.rsplit("/", 1)[-1]
        if name not in layouts:
            continue
        try:
            data = decode(raw)
        except CdrError:
            malformed += 1
            continue
        if len(data) != len(layouts[name]):
            malformed += 1
            continue
        arrays.setdefault(name, []).append((log_ns, data))
    return arrays, malformed


def run_layouts(bag_dir: Path, config: Path | None = None) -> dict[str, tuple]:
    """The topic layouts of the run a bag belongs to: from its parameters file (``config``, or the run's
    config.yaml beside the bag; the defaults if there is none). ConfigError if that file is bad."""

    from .graph import load_run_config
    from .params import load_experiment
    config = config or Path(bag_dir).parent / "config.yaml"
    return load_run_config(config).topics if config.exists() else load_experiment(None).topics
