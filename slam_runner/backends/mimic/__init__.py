"""The built-in RTAB-Map mimic: its per-frame control flow, registration, pose graph and parameters."""
