"""``bench run --sensing``: the robot that learns its world, and the benchmark side of its runs."""
