"""Simulation: a robot moving under its equations of motion (forward dynamics integrated in time).

``model.py`` compiles the equations one step needs, ``inputs.py`` the torque inputs,
``run.py`` the integrators (rk4, semi-implicit Euler, the midpoint variational integrator)
and the energy bookkeeping. A question package (docs/architecture.md): it returns
arrays, render/simulation.py words them and record.py sends them to rerun.
"""
