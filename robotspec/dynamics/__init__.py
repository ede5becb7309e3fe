"""Equations of motion: Euler-Lagrange and Newton-Euler."""
