"""Worlds to benchmark: the bundled worlds, generated families, reference lengths."""
