"""One module per ``bench`` subcommand (see ``benchmarks.cli``)."""
