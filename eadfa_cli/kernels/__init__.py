"""numba kernels only: arrays and scalars in, arrays out, no module globals read.

Importing this package imports numba; the CLI does so only inside commands that compute.
Every kernel has a plain-Python twin in ``tests/reference.py``.
"""
