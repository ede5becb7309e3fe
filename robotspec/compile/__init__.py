"""Straight-line programs, operation counts and numeric kernels: what every numeric route runs on."""
