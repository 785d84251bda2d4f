"""``python -m devdraw``: the ``devdraw`` command."""

from devdraw.cli import main

raise SystemExit(main())
