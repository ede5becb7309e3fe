"""The kinematic tree: link transforms, frames, Jacobians."""
