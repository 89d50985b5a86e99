"""Presenting: number formats and text tables, the progress bar, pictures and meshes, the HTML report."""
