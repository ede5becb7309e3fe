"""``identify -o identified.yaml``: the input robot written back as a spec with the identified parameters.

The input spec's document (a URDF's: the spec document written from it with the
command's --tip, robotspec.spec.loader.spec_text, read by the cli) with,
per link, ``mass``, ``com`` and ``inertia`` replaced by those of the standard
parameters beta (the inverse of the parallel-axis theorem of
robotspec.identify.regressor: m = M, c = MS / M, I_c = J - m (c.c 1 - c c^T); a
link of zero mass keeps com [0, 0, 0] and I_c = J), and the drives: fv into
``friction.viscous`` (less the spec's ``damping``, which fv includes) or, without
friction, ``damping``; fc into ``friction.coulomb``, f0 into ``friction.offset``,
Ia into ``motor.inertia`` (Ia / gear_ratio^2). Each replaced value carries a comment
saying where it came from; numbers are written with 17 significant digits, so the
written spec's regressor times its parameters gives the fitted torques to rounding.
"""

from __future__ import annotations

import numpy as np
import yaml

from robotspec.identify.regressor import DRIVE_NAMES
from robotspec.spec.expr import as_sympy

INERTIA_KEYS = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")


def _number(x: float) -> float:
    return float(f"{float(x):.17g}") + 0.0


def centroidal(body) -> tuple[float, list[float], dict]:
    """(mass, com, inertia keys) of ten parameters XX XY XZ YY YZ ZZ MX MY MZ M (module docstring)."""
    XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M = (float(x) for x in body)
    J = np.array([[XX, XY, XZ], [XY, YY, YZ], [XZ, YZ, ZZ]])
    h = np.array([MX, MY, MZ])
    c = h / M if M != 0 else np.zeros(3)
    inertia = J - M * (float(c @ c) * np.eye(3) - np.outer(c, c)) if M != 0 else J
    keys = dict(zip(INERTIA_KEYS, (inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2],
                                   inertia[1, 2])))
    return M, [float(x) for x in c], keys


def _flow(value) -> str:
    text = yaml.safe_dump(value, default_flow_style=True, width=10 ** 6, allow_unicode=True)
    return text.removesuffix("\n").removesuffix("\n...").strip()


def identified_spec(text: str, spec, result, identified, label: str) -> str:
    """The YAML text of the identified robot (module docstring): ``text`` is the YAML the robot
    ``spec`` was loaded from (robotspec.spec.loader.spec_text), with a URDF's --tip."""
    document = yaml.safe_load(text)
    method = identified.fit.method
    source = f"identified by robotspec identify --method {method} from {label}"
    beta = {p.name: float(x) for p, x in zip(result.standard, identified.beta)}
    by_link: dict[int, dict] = {}
    for p in result.standard:
        by_link.setdefault(p.link, {})[p.kind] = beta[p.name]
    notes = {}
    values = spec.parameter_values()
    for link, fields in zip(spec.links, document.get("links", [])):
        kinds = by_link.get(link.index, {})
        comments = {}
        if "M" in kinds:
            mass, com, inertia = centroidal([kinds[k] for k in ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY",
                                                                  "MZ", "M")])
            fields["mass"] = _number(mass)
            fields["com"] = [_number(x) for x in com]
            fields["inertia"] = {k: _number(v) for k, v in inertia.items()}
            for key in ("mass", "com", "inertia"):
                comments[key] = source
        damping = float(as_sympy(link.damping).xreplace(values)) if link.damping is not None else 0.0
        if "fv" in kinds:
            if link.friction is not None and link.friction.viscous is not None:
                fields.setdefault("friction", {})["viscous"] = _number(kinds["fv"] - damping)
                comments["friction"] = source + " (fv less the spec's damping)"
            else:
                fields["damping"] = _number(kinds["fv"])
                comments["damping"] = source + " (fv)"
        for kind, key in (("fc", "coulomb"), ("f0", "offset")):
            if kind in kinds:
                fields.setdefault("friction", {})[key] = _number(kinds[kind])
                comments["friction"] = source
        if "Ia" in kinds and link.motor is not None:
            ratio = float(as_sympy(link.motor.gear_ratio).xreplace(values))
            fields.setdefault("motor", {})["inertia"] = _number(kinds["Ia"] / ratio ** 2)
            comments["motor"] = source + " (Ia / gear_ratio^2)"
        notes[id(fields)] = comments
    header = [f"# {spec.name}: {source}.",
              "# Replaced per link: mass, com, inertia (the standard parameters of the fit: they reproduce its "
              "base parameters; the rest nearest the spec's values)" + (", and " + ", ".join(DRIVE_NAMES) +
                                                                       " where the spec has them" if any(
                                                                           k in DRIVE_NAMES for kinds in
                                                                           by_link.values() for k in kinds) else "")
              + "."]
    if not identified.physical:
        header += [f"# warning: {w}" for w in identified.warnings(result)]
    lines = list(header)
    top = {k: v for k, v in document.items() if k != "links"}
    lines += yaml.safe_dump(top, sort_keys=False, allow_unicode=True, width=10 ** 6).splitlines()
    lines.append("links:")
    for fields in document.get("links", []):
        comments = notes.get(id(fields), {})
        first = True
        for key, value in fields.items():
            text = f"{key}: {_flow(value)}"
            if key in comments:
                text += f"  # {comments[key]}"
            lines.append(("  - " if first else "    ") + text)
            first = False
    return "\n".join(lines) + "\n"
