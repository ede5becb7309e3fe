"""The robot description: YAML -> frozen RobotSpec, safe expressions, errors with positions."""
