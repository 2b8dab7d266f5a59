"""Helpers shared by the graph tests (importable: tests/graph is on sys.path)."""
from __future__ import annotations

import time
from pathlib import Path

import yaml


def wait_for_recorded(bag: Path, topic: str, count: int, timeout_s: float = 120.0) -> bool:
    """Wait until the bag's finalized files hold `count` messages of `topic`.

    metadata.yaml lists finalized files only, and the recorder finalizes a file every
    split interval whether or not the run has started, so the file list alone says
    nothing about completion: the message count does.
    """
    metadata = bag / 'metadata.yaml'
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if metadata.exists():
            info = yaml.safe_load(metadata.read_text())['rosbag2_bagfile_information']
            if any(t['topic_metadata']['name'] == topic and t['message_count'] >= count
                   for t in info['topics_with_message_count']):
                return True
        time.sleep(0.2)
    return False
