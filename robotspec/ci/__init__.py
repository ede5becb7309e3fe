"""Canonical derived files, semantic diff, check against committed derivations."""
