"""Inverse kinematics: closed forms derived from the spec (closed_form, on equations, search, steps,
families), their generated NumPy/C (program, on program_lines, flips, program_text), the general 6R
by elimination (elimination), their branches (branches), and solving for a target pose, in closed
form or numerically (solve, target, line)."""
