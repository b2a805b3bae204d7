"""``python -m orthodiff``: the same as the ``orthodiff`` command (and ``python -m
orthodiff.cli``)."""

import sys

from .cli import main

if __name__ == "__main__":  # pragma: no cover - importing (e.g. by a doctest walk) runs nothing
    sys.exit(main())
