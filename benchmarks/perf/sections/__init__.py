"""The speed suite's sections, one module each; ``spherebench.benchmarks.perf.suite`` runs them."""
