"""``python -m hybridplan.repro.criteria [TARGET ...]``: freeze criteria (default: those not frozen yet).

After changing a criterion's code or text, say what changed and why in its
``provenance`` ("revised after the freeze (<date>): ..."), then re-freeze it
here; ``tests/test_freeze.py`` fails until both are done.
"""

import sys

from ..freeze import FROZEN_FILE, update_frozen

if __name__ == "__main__":
    names = sys.argv[1:]
    try:
        out = update_frozen(names or None)
    except KeyError as e:
        print(f"hybridplan: error: {e.args[0]}", file=sys.stderr)
        sys.exit(2)
    print(f"froze {', '.join(names) if names else 'the criteria not frozen yet'}; {len(out['criteria'])} in {FROZEN_FILE}")
