"""Identification: the regressor, base parameters, exciting trajectories and least-squares fits."""
