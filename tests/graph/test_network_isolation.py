"""No DDS packet leaves this machine while two nodes talk (issue 2, DESIGN.md section 2).

tcpdump captures RTPS packets (UDP payload starting with the magic 'RTPS') and
DDS multicast on every non-loopback interface while a publisher and a
subscriber exchange messages, and finds none. As the positive control, the same
filter captures RTPS discovery traffic on the loopback interface, proving that
the capture would see DDS if it left. (Bound sockets are not evidence either
way: Fast DDS binds receive sockets it never sends from.)
"""
from __future__ import annotations

import os
import shutil
import subprocess
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.graph

RTPS_FILTER = '(udp and udp[8:4] = 0x52545053) or (dst net 239.255.0.0/16)'


IFF_UP = 0x1


def _interfaces_up() -> list[str]:
    """Interfaces that are administratively up (a down one cannot carry a packet)."""
    return sorted(p.name for p in Path('/sys/class/net').iterdir()
                  if int((p / 'flags').read_text(), 16) & IFF_UP)


def _start_capture(iface: str, pcap: Path) -> subprocess.Popen:
    proc = subprocess.Popen(['tcpdump', '-i', iface, '-n', '-U', '-w', str(pcap), RTPS_FILTER],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    line = proc.stderr.readline()  # "listening on IFACE, ..." once the capture is armed
    assert 'listening on' in line, f'tcpdump on {iface} did not start: {line}'
    return proc


def _packet_count(pcap: Path) -> int:
    out = subprocess.run(['tcpdump', '-n', '-r', str(pcap)], capture_output=True, text=True)
    return len(out.stdout.splitlines())


@pytest.fixture
def tcpdump():
    if shutil.which('tcpdump') is None or os.geteuid() != 0:
        if os.environ.get('CI'):
            pytest.fail('tcpdump (root) is required in CI: scripts/test_deps.sh installs it')
        pytest.skip('needs tcpdump and root (scripts/test_deps.sh installs it)')


def test_no_dds_packet_leaves_the_machine(tcpdump, processes, tmp_path):
    captures = {iface: (tmp_path / f'{iface}.pcap') for iface in _interfaces_up()}
    dumps = {iface: _start_capture(iface, pcap) for iface, pcap in captures.items()}
    try:
        out = tmp_path / 'received.jsonl'
        subscriber = processes.start_node_script('state_subscriber', '200', str(out))
        processes.start_node_script('state_publisher', '200', '8')
        subscriber.communicate(timeout=60)
        assert subscriber.returncode == 0
        time.sleep(1.0)  # discovery announcements keep going: give them time to show up
    finally:
        processes.stop_all()
        for dump in dumps.values():
            dump.terminate()
            dump.wait(timeout=10)
    counts = {iface: _packet_count(pcap) for iface, pcap in captures.items()}
    assert counts.pop('lo') > 0, 'positive control: RTPS on loopback must be captured'
    assert counts, 'no non-loopback interface to check'
    assert all(n == 0 for n in counts.values()), f'DDS packets left the machine: {counts}'
