"""Rendering reads results; it never computes plans or runs. matplotlib (Agg) only here."""
