"""One thin file per command. Keep module-level imports light (no numpy/numba/matplotlib)."""
