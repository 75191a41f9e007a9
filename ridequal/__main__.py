"""``python -m ridequal`` is the ``ridequal`` command."""

from ridequal.cli.main import main

main()
