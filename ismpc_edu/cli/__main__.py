"""``python -m ismpc_edu.cli``: the ``ismpc-edu`` command."""

from ismpc_edu.cli.main import main

raise SystemExit(main())
