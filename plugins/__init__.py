"""eadfa's built-in plugins (installed as package ``eadfa_plugins``).

They register through the ``eadfa.plugins`` entry-point group exactly as a third-party package
would: see ``[project.entry-points."eadfa.plugins"]`` in pyproject.toml.
"""
