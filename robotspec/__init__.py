"""robotspec: a robot's kinematics and dynamics from a YAML description.

The library API::

    spec = load_spec("specs/puma560.yaml")
    fk = forward_kinematics(spec)          # H_{i-1}^i, H_0^i, end effector
    J = geometric_jacobian(fk)             # [J_v; J_omega], world frame
    J = point_jacobian(spec, "wrist")      # at the wrist centre (or end_effector, a link)
    result = singularities(spec)           # factored, solved, named, verified
    eom = equations_of_motion(spec)        # D(q) qdd + C(q, qd) qd + g(q) = tau

Every name is imported on first use, so that ``import robotspec`` (and
``robotspec --help``) loads neither sympy nor numpy nor rerun.
"""

__version__ = "0.1.0"

_LAZY = {
    "Diagnostic": "spec.errors", "RobotspecError": "spec.errors", "SpecError": "spec.errors",
    "RobotSpec": "spec.loader", "load_spec": "spec.loader", "loads_spec": "spec.loader",
    "ForwardKinematics": "kinematics.forward", "forward_kinematics": "kinematics.forward",
    "geometric_jacobian": "kinematics.forward",
    "SingularityAnalysis": "singular.results", "singularities": "singular.analysis",
    "spherical_wrist": "kinematics.structure",
    "jacobian_measures": "singular.jacobian", "point_jacobian": "singular.jacobian",
    "EquationsOfMotion": "dynamics.lagrange", "equations_of_motion": "dynamics.lagrange",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib
        return getattr(importlib.import_module(f"robotspec.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'robotspec' has no attribute {name!r}")


__all__ = ["__version__", *_LAZY]
