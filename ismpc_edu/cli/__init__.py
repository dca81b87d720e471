"""The command line ``ismpc-edu`` (:mod:`ismpc_edu.cli.main`): argparse, ``--set`` parsing and
the subcommands; the layer above every other."""
