"""The ``clvo`` command: one entry point, one module per sub-command, heavy imports inside each."""
