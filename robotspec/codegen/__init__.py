"""Straight-line programs, NumPy/C/Python printers, operation counts, numeric kernels."""
