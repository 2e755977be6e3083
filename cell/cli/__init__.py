"""The ``dexlift`` command line: one module per subcommand, ``main`` dispatches."""
