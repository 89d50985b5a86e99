"""One module per ``bench`` subcommand (see ``spherebench.benchmarks.cli``)."""
