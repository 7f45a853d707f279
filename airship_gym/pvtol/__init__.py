"""PVTOL aircraft (Zhu & Chen 2019): pure dynamics and references, no gym."""
