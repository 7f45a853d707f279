"""Airship with ballast and balloonet (Liu, Wu & Hu 2010): pure physics, no gym."""
