"""Frequency weightings as data (per standard and edition) and their design to digital filters."""
