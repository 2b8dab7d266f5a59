"""Rebuild a readable bag from what a crashed recorder left on disk.

A recorder killed by SIGKILL leaves finalized .mcap files plus one unfinished
file without summary or footer, which readers refuse. `recover_bag` scans every
file record by record (CRC-checked), keeps the finalized ones, rewrites the
unfinished one from its complete chunks (the original is kept as
``*.mcap.truncated``) and writes metadata.yaml anew. What is lost is the tail
of the unfinished file that never reached the disk as a whole chunk: at most
one split interval.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from mcap.exceptions import McapError
from mcap.records import Channel, Footer, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from hydrotest_bringup.bag.metadata import (
    METADATA_FILE,
    FileInfo,
    TopicInfo,
    metadata_document,
    write_metadata,
)
from hydrotest_bringup.bag.schemas import type_description_hash
from hydrotest_bringup.bag.writer import LIBRARY
from hydrotest_bringup.errors import BagError, SchemaError


@dataclass
class _Scan:
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Message] = field(default_factory=list)
    metadata: list[Metadata] = field(default_factory=list)
    complete: bool = False


@dataclass(frozen=True)
class RecoveryReport:
    """What `recover_bag` found: files kept as they were, files rebuilt, messages per topic."""

    finalized_files: tuple[str, ...]
    rebuilt_files: tuple[str, ...]
    message_counts: dict[str, int]


def _scan(path: Path) -> _Scan:
    scan = _Scan()
    with path.open('rb') as stream:
        try:
            for record in StreamReader(stream, validate_crcs=True).records:
                if isinstance(record, Schema):
                    scan.schemas[record.id] = record
                elif isinstance(record, Channel):
                    scan.channels[record.id] = record
                elif isinstance(record, Message):
                    scan.messages.append(record)
                elif isinstance(record, Metadata):
                    scan.metadata.append(record)
                elif isinstance(record, Footer):
                    scan.complete = True
        except (McapError, EOFError, ValueError, struct.error):
            scan.complete = False  # truncated: keep the complete records read so far
    return scan


def _rewrite(path: Path, scan: _Scan) -> None:
    tmp = path.with_suffix('.mcap.tmp')
    with tmp.open('wb') as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD)
        writer.start(profile='ros2', library=LIBRARY)
        for record in scan.metadata:
            writer.add_metadata(record.name, record.metadata)
        schema_ids = {sid: writer.register_schema(s.name, s.encoding, s.data)
                      for sid, s in scan.schemas.items()}
        channel_ids = {cid: writer.register_channel(c.topic, c.message_encoding,
                                                    schema_ids.get(c.schema_id, 0), c.metadata)
                       for cid, c in scan.channels.items()}
        for m in scan.messages:
            writer.add_message(channel_ids[m.channel_id], log_time=m.log_time, data=m.data,
                               publish_time=m.publish_time, sequence=m.sequence)
        writer.finish()
    path.rename(path.with_suffix('.mcap.truncated'))
    tmp.rename(path)


def _old_metadata(bag_dir: Path) -> dict:
    try:
        doc = yaml.safe_load((bag_dir / METADATA_FILE).read_text())
        return doc['rosbag2_bagfile_information']
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return {}


def _topic_info(channel: Channel, schema: Schema | None, old_hashes: dict[str, str]) -> TopicInfo:
    type_name = schema.name if schema else ''
    try:
        digest = type_description_hash(type_name)
    except SchemaError:
        digest = old_hashes.get(channel.topic, '')
    qos = (yaml.safe_load(channel.metadata.get('offered_qos_profiles', '')) or [{}])[0]
    return TopicInfo(channel.topic, type_name, digest, qos.get('reliability', 'reliable'),
                     qos.get('durability', 'volatile'), int(qos.get('depth', 1000)),
                     qos.get('history', 'keep_all'))


def _index(path: Path) -> int:
    return int(path.stem.rsplit('_', 1)[-1]) if path.stem.rsplit('_', 1)[-1].isdigit() else 0


def recover_bag(bag_dir: str | Path) -> RecoveryReport:
    """Make `bag_dir` a readable rosbag2 bag again; see the module docstring."""
    bag_dir = Path(bag_dir)
    paths = sorted(bag_dir.glob('*.mcap'), key=_index)
    if not paths:
        raise BagError(f'{bag_dir}: no .mcap files to recover')
    old = _old_metadata(bag_dir)
    old_hashes = {t['topic_metadata']['name']: t['topic_metadata'].get('type_description_hash', '')
                  for t in old.get('topics_with_message_count', [])}
    topics: dict[str, TopicInfo] = {}
    files, finalized, rebuilt = [], [], []
    for path in paths:
        scan = _scan(path)
        if not scan.complete:
            _rewrite(path, scan)
            rebuilt.append(path.name)
        else:
            finalized.append(path.name)
        info = FileInfo(path.name)
        for m in scan.messages:
            channel = scan.channels[m.channel_id]
            if channel.topic not in topics:
                topics[channel.topic] = _topic_info(
                    channel, scan.schemas.get(channel.schema_id), old_hashes)
            info.add(channel.topic, m.log_time)
        files.append(info)
    write_metadata(bag_dir, metadata_document(list(topics.values()), files,
                                              old.get('custom_data') or {}))
    counts = {name: sum(f.counts.get(name, 0) for f in files) for name in topics}
    return RecoveryReport(tuple(finalized), tuple(rebuilt), counts)
