"""``python -m orthodiff.cli``: the same as the ``orthodiff`` command."""

import sys

from . import main

if __name__ == "__main__":  # pragma: no cover - importing (e.g. by a doctest walk) runs nothing
    sys.exit(main())
