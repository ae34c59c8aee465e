"""Capillary bridge laws (filled in by the capillary-laws work)."""
