"""``bench import``: meshes and point clouds made into sphere worlds with a proven bound (docs/import.md).

``cover`` builds the sphere cover (numpy only), ``sources`` reads the files, ``assemble`` makes the world.
"""
