"""``python -m expnet.cli``: the same as the ``expnet`` command."""

from expnet.cli import main

main()
