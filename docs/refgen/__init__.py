"""The generators of the reference pages (``docs/gen_reference.py`` runs them): one module per
page, ``markdown`` the text helpers they share. Not part of the installed package."""
