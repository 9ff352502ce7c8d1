"""``python -m exeplan``: the ``exeplan`` command."""

from exeplan.cli import main

raise SystemExit(main())
