"""Closed chains: loop equations, assembly (fk, ik), mobility checks, singularities and dynamics."""
