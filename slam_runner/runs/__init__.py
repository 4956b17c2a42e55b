"""Whole mapping runs: the closed loop and its explorer, replay and recordings, the result, `simulate`."""
