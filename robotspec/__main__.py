"""``python -m robotspec``: the same as the ``robotspec`` command."""

from robotspec.cli import main

main()
