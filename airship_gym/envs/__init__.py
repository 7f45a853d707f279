"""Gymnasium environments (thin layers over the pure dynamics modules)."""
