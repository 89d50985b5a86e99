"""Spherebench toolkit: sphere worlds, the validity rule, metrics, the planner interface."""

__version__ = "0.1.0"
