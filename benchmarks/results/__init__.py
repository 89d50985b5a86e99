"""The results file: writing it, loading it, its statistics (``bench report``), the OMPL log."""
