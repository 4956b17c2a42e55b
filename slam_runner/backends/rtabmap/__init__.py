"""Real RTAB-Map 0.23.8: locating and installing it, its parameters, the bridge process and the back-end on it."""
