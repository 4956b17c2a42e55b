"""Ground truth: how far a run's map and path are from the world's, and the measures a study may use."""
