"""Trigonometric normal forms, factoring, compact printed forms, canonical text of expressions."""
