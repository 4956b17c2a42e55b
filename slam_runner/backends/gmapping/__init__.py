"""Real GMapping (openslam_gmapping): locating and installing it, its parameters, the bridge and the back-end on it."""
