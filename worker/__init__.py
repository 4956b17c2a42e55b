"""The rq side: adapts slam_runner (and configured real runners) to queue jobs. Knows nothing of HTTP."""
