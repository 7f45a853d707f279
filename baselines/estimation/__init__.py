"""State estimation in front of the baselines (filled in below)."""
