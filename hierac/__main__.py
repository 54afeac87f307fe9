"""``python -m hierac``: the ``hierac`` command line (see :mod:`hierac.cli`)."""

from hierac.cli import main

raise SystemExit(main())
