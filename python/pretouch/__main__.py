"""``python -m pretouch``: the command-line interface (see :mod:`pretouch.cli`)."""

from .cli import main

raise SystemExit(main())
