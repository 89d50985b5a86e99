"""Sections that measure Spherebench at its limits: against VAMP's vectorized RRT-Connect
(``vamp_headline``), and the checker's cost up to 100,000 spheres (``checker_scaling``)."""
