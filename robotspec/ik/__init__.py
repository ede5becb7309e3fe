"""Inverse kinematics: closed forms derived from the spec (closed_form), their branches
(branches), and solving for a target pose, in closed form or numerically (solve)."""
