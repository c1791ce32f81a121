"""``python -m seqbook``: see :mod:`seqbook.cli`."""

from seqbook.cli import main

raise SystemExit(main())
