"""``python -m wfmon.cli``: the ``wfmon`` command without its console script."""

from wfmon.cli.main import main

main()
