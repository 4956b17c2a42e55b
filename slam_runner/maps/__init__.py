"""Occupancy maps: the grid type, its assembly from scans, map files and their codec, the thesis metrics, pictures."""
