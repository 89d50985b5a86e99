"""The offline HTML report: the page, its charts, the 3D scene, shared helpers."""
