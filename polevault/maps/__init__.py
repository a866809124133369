"""Takeoff maps: the ideal takeoff over a grid, solved by continuation, and the spring peaks."""
