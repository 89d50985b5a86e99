"""The one declaration of Spherebench's version (pyproject.toml reads it; ``spherebench.__version__``)."""

__version__ = "0.2.0"
