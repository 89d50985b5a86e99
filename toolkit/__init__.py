"""Spherebench toolkit: sphere worlds, the validity rule, metrics, the planner interface."""

__version__ = "0.2.0"  # the one declaration of the version (pyproject.toml reads it)
