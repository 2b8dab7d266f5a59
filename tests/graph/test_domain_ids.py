"""Test graphs never share a ROS domain, also across pytest sessions on one machine."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from graph_helpers import DOMAIN_IDS, own_domain_id

# another process claims every id it can, nested (each held while it claims the next)
CLAIM_ALL = '''
import contextlib, json, sys
sys.path.insert(0, sys.argv[1])
from graph_helpers import own_domain_id
got = []
with contextlib.ExitStack() as stack:
    try:
        while True:
            got.append(stack.enter_context(own_domain_id()))
    except RuntimeError:
        pass
print(json.dumps(got))
'''


def test_a_domain_id_held_here_is_never_given_to_another_process():
    with own_domain_id() as mine, own_domain_id() as second:
        assert mine != second and {mine, second} <= set(DOMAIN_IDS)
        out = subprocess.run([sys.executable, '-c', CLAIM_ALL, str(Path(__file__).parent)],
                             capture_output=True, text=True, timeout=60, check=True).stdout
        theirs = json.loads(out)
    assert mine not in theirs and second not in theirs
    assert len(theirs) == len(set(theirs)) and set(theirs) <= set(DOMAIN_IDS)
    # the rest is free (less what other sessions on this machine hold right now)
    assert len(theirs) > len(DOMAIN_IDS) // 2
