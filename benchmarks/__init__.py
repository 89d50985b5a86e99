"""The benchmark runner, its reports and the ``bench`` command line."""
