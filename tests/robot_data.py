"""Every robot of specs/ (and tests/data/), typed here as plain Python numbers from its sources.

The numbers are copied from the sources each spec's header cites (Corke's
mdl_puma560.m and mdl_stanford.m, Franka's DH table with Gaz et al. 2019, UR's
DH table with the cylinder inertias, Spong's tables), NOT read from the YAML,
so that tests/reference.py and Pinocchio (tests/test_pinocchio.py) built from
them are independent of robotspec's loader; tests/test_robot_data.py checks the
loader's parsed spec against this data.

Each robot is a function of its parameters. Parameters the spec gives a value
keep that value as the default; the spec's symbolic parameters (value null)
have no default and get their typed sample values from ``SAMPLES``.
``robot(name, **values)`` builds the :class:`reference.Robot`.

Conventions are reference.py's: a revolute joint's ``theta`` and a prismatic
joint's ``d`` hold the constant offset (the joint value at q = 0), ``drive`` the
row of the coordinate map (joint value = offset + drive . q); ``com`` and the
inertia about the COM are in link i's DH frame; gravity in the base frame.
"""

from __future__ import annotations

import os
import sys
from math import pi

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from reference import PointSpring, Robot, SerialLink, TreeLink, transl  # noqa: E402

DEG = pi / 180
INCH = 0.0254


def inertia(ixx=0.0, iyy=0.0, izz=0.0, ixy=0.0, ixz=0.0, iyz=0.0) -> np.ndarray:
    """The inertia matrix [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]] about the COM."""
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)


def link(joint, drive, a=0.0, alpha=0.0, d=0.0, theta=0.0, mass=0.0, com=(0.0, 0.0, 0.0), I=None, parent=None,
         name="", motor=0.0, damping=0.0, spring=None, index=None):
    """One TreeLink; ``parent`` defaults to the previous link (set by ``chain``)."""
    body = SerialLink(joint, a=a, alpha=alpha, d=d, theta=theta, mass=mass, com=com,
                      inertia=np.zeros((3, 3)) if I is None else I)
    return TreeLink(body, parent=-1 if parent is None else parent, drive=drive, name=name, motor=motor,
                    damping=damping, spring=spring)


def unit(n, k, sign=1.0):
    """The coordinate-map row of a joint driven by coordinate k (0-based) alone."""
    row = [0.0] * n
    row[k] = sign
    return row


def chain(links):
    """Give every link without an explicit parent the previous link as parent."""
    for i, item in enumerate(links, 1):
        if item.parent == -1:
            item.parent = i - 1
    return links


# ----------------------------------------------------------------------------
# the robots


def belt_2r(I1, I2, k, l1=1.0, l2=0.8, m1=2.0, m2=1.5, g=9.81):
    """Seed Q7-Q8, Spong Sec. 7.4 remotely driven link: absolute angles, theta2 = q2 - q1,
    uniform links, a zero-length spring from the tip (frame 2's origin) to the base origin."""
    return Robot("planar-2r-belt", ["q1", "q2"], chain([
        link("R", [1, 0], a=l1, mass=m1, com=(-l1 / 2, 0, 0), I=inertia(izz=I1), name="upper"),
        link("R", [-1, 1], a=l2, mass=m2, com=(-l2 / 2, 0, 0), I=inertia(izz=I2), name="fore"),
    ]), gravity=(0, -g, 0), springs=[PointSpring(2, (0, 0, 0), (0, 0, 0), k, "tip_spring")])


def cartesian_ppp(l0, g=9.81):
    """Seed Q5: three slides, (a, alpha, d, theta) = (0, 90, l0 + d1, 90), (0, -90, d2, 90), (0, 0, d3, 0)."""
    return Robot("cartesian-ppp", ["d1", "d2", "d3"], chain([
        link("P", unit(3, 0), alpha=pi / 2, d=l0, theta=pi / 2, name="slide1"),
        link("P", unit(3, 1), alpha=-pi / 2, theta=pi / 2, name="slide2"),
        link("P", unit(3, 2), name="slide3"),
    ]), gravity=(0, 0, -g))


def cylindrical(d1, g=9.81):
    """Spong Ch. 3 three-link cylindrical robot: (0, 0, d1, q1), (0, -90, d2*, 0), (0, 0, d3*, 0)."""
    return Robot("cylindrical", ["q1", "d2", "d3"], chain([
        link("R", unit(3, 0), d=d1, name="column"),
        link("P", unit(3, 1), alpha=-pi / 2, name="carriage"),
        link("P", unit(3, 2), name="arm"),
    ]), gravity=(0, 0, -g))


def five_bar(l1, l2, l3, l4, lc1, lc2, lc3, lc4, m1, m2, m3, m4, I1, I2, I3, I4, g):
    """Spong Sec. 7.4 five-bar linkage as a tree in absolute angles: links 1, 2 on the base
    (theta q1, q2), link 3 on link 2 (theta q1 - q2), link 4 on link 1 (theta q2 - q1), COM of
    link 4 at l4 + lc4 back along x4; the end effector is link 3."""
    return Robot("five-bar", ["q1", "q2"], [
        link("R", [1, 0], a=l1, mass=m1, com=(lc1 - l1, 0, 0), I=inertia(izz=I1), parent=0, name="link1"),
        link("R", [0, 1], a=l2, mass=m2, com=(lc2 - l2, 0, 0), I=inertia(izz=I2), parent=0, name="link2"),
        link("R", [1, -1], a=l3, mass=m3, com=(lc3 - l3, 0, 0), I=inertia(izz=I3), parent=2, name="link3"),
        link("R", [-1, 1], a=l4, mass=m4, com=(-(l4 + lc4), 0, 0), I=inertia(izz=I4), parent=1, name="link4"),
    ], gravity=(0, -g, 0), end_effector=3)


def panda(g=9.81):
    """Franka's modified DH (a_{i-1}, d_i, alpha_{i-1}) and flange d = 0.107; masses, COMs and
    inertias of Gaz et al., RA-L 2019, Tables VIII-IX (in the modified-DH frame i)."""
    rows = [  # a_{i-1}, d_i, alpha_{i-1}
        (0, 0.333, 0), (0, 0, -pi / 2), (0, 0.316, pi / 2), (0.0825, 0, pi / 2),
        (-0.0825, 0.384, -pi / 2), (0, 0, pi / 2), (0.088, 0, pi / 2)]
    masses = [4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 7.35522e-01]
    coms = [(3.875e-03, 2.081e-03, 0), (-3.141e-03, -2.872e-02, 3.495e-03),
            (2.7518e-02, 3.9252e-02, -6.6502e-02), (-5.317e-02, 1.04419e-01, 2.7454e-02),
            (-1.1953e-02, 4.1065e-02, -3.8437e-02), (6.0149e-02, -1.4117e-02, -1.0517e-02),
            (1.0517e-02, -4.252e-03, 6.1597e-02)]
    inertias = [  # ixx, iyy, izz, ixy, ixz, iyz
        (7.0337e-01, 7.0661e-01, 9.1170e-03, -1.3900e-04, 6.7720e-03, 1.9169e-02),
        (7.9620e-03, 2.8110e-02, 2.5995e-02, -3.9250e-03, 1.0254e-02, 7.0400e-04),
        (3.7242e-02, 3.6155e-02, 1.0830e-02, -4.7610e-03, -1.1396e-02, -1.2805e-02),
        (2.5853e-02, 1.9552e-02, 2.8323e-02, 7.7960e-03, -1.3320e-03, 8.6410e-03),
        (3.5549e-02, 2.9474e-02, 8.6270e-03, -2.1170e-03, -4.0370e-03, 2.2900e-04),
        (1.9640e-03, 4.3540e-03, 5.4330e-03, 1.0900e-04, -1.1580e-03, 3.4100e-04),
        (1.2516e-02, 1.0027e-02, 4.8150e-03, -4.2800e-04, -1.1960e-03, -7.4100e-04)]
    links = [link("R", unit(7, i), a=a, d=d, alpha=alpha, mass=masses[i], com=coms[i], I=inertia(*inertias[i]),
                  name=f"link{i + 1}") for i, (a, d, alpha) in enumerate(rows)]
    return Robot("panda", [f"q{i}" for i in range(1, 8)], chain(links), convention="modified", gravity=(0, 0, -g),
                 tool=transl(0, 0, 0.107))


def planar_2r(l1, l2, lc1, lc2, m1, m2, I1, I2, g):
    """Spong Sec. 7.4 planar elbow: (l1, 0, 0, q1), (l2, 0, 0, q2), COMs lc_i from joint i."""
    return Robot("planar-2r", ["q1", "q2"], chain([
        link("R", [1, 0], a=l1, mass=m1, com=(lc1 - l1, 0, 0), I=inertia(izz=I1), name="link1"),
        link("R", [0, 1], a=l2, mass=m2, com=(lc2 - l2, 0, 0), I=inertia(izz=I2), name="link2"),
    ]), gravity=(0, -g, 0))


def planar_3r(l1=1.0, l2=0.8, l3=0.5, m1=2.0, m2=1.5, m3=0.8, g=9.81):
    """Planar 3R of uniform slender rods: COM at the middle, iyy = izz = m l^2 / 12."""
    return Robot("planar-3r", ["q1", "q2", "q3"], chain([
        link("R", unit(3, i), a=l, mass=m, com=(-l / 2, 0, 0), I=inertia(iyy=m * l**2 / 12, izz=m * l**2 / 12),
             name=f"link{i + 1}") for i, (l, m) in enumerate([(l1, m1), (l2, m2), (l3, m3)])
    ]), gravity=(0, -g, 0))


PUMA_PUBLISHED_INERTIA = [(0, 0.35, 0), (0.13, 0.524, 0.539), (0.066, 0.086, 0.0125), (1.8e-3, 1.3e-3, 1.8e-3),
                          (0.3e-3, 0.4e-3, 0.3e-3), (0.15e-3, 0.15e-3, 0.04e-3)]
"""Corke's mdl_puma560.m moments [Ixx Iyy Izz] as published (link 3's break the triangle inequality)."""


def puma560(a2=0.4318, a3=0.0203, d3=0.15005, d4=0.4318, g=9.81):
    """Corke's mdl_puma560.m (standard DH, params of 8/95): alpha = 90, 0, -90, 90, -90, 0;
    m, r, I = [Ixx Iyy Izz] (products zero), Jm and G; m1 = 0. The spec's correction of link 3's
    moments (0.066, 0.086, 0.0125 published): 0.01 added to its ixx and izz, taken from link 1's iyy
    (0.35 published), which leaves the dynamics unchanged (PUMA_PUBLISHED_INERTIA, test_robot_data)."""
    alpha = [pi / 2, 0, -pi / 2, pi / 2, -pi / 2, 0]
    a = [0, a2, a3, 0, 0, 0]
    d = [0, 0, d3, d4, 0, 0]
    m = [0, 17.4, 4.8, 0.82, 0.34, 0.09]
    r = [(0, 0, 0), (-0.3638, 0.006, 0.2275), (-0.0203, -0.0141, 0.070), (0, 0.019, 0), (0, 0, 0), (0, 0, 0.032)]
    I = [(0, 0.34, 0), (0.13, 0.524, 0.539), (0.076, 0.086, 0.0225), (1.8e-3, 1.3e-3, 1.8e-3),
         (0.3e-3, 0.4e-3, 0.3e-3), (0.15e-3, 0.15e-3, 0.04e-3)]
    Jm = [200e-6, 200e-6, 200e-6, 33e-6, 33e-6, 33e-6]
    G = [-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686]
    return Robot("puma560", [f"q{i}" for i in range(1, 7)], chain([
        link("R", unit(6, i), a=a[i], alpha=alpha[i], d=d[i], mass=m[i], com=r[i], I=inertia(*I[i]),
             motor=G[i]**2 * Jm[i], name=f"link{i + 1}") for i in range(6)
    ]), gravity=(0, 0, -g))


PUMA_SYMBOLIC_NAMES = ["a2", "a3", "d3", "d4", "g"] + [
    f"{p}{i}" for i in range(1, 7) for p in ("m", "cx", "cy", "cz", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")]


def puma560_symbolic(**p):
    """Corke's PUMA structure (as puma560) with every length, mass, COM and inertia a parameter:
    m<i>, [cx<i>, cy<i>, cz<i>], Ixx<i> ... Iyz<i> about the COM in frame i."""
    if set(p) != set(PUMA_SYMBOLIC_NAMES):
        raise TypeError(f"puma560-symbolic takes {PUMA_SYMBOLIC_NAMES}, got {sorted(p)}")
    alpha = [pi / 2, 0, -pi / 2, pi / 2, -pi / 2, 0]
    a = [0, p["a2"], p["a3"], 0, 0, 0]
    d = [0, 0, p["d3"], p["d4"], 0, 0]
    links = []
    for i in range(6):
        k = i + 1
        links.append(link("R", unit(6, i), a=a[i], alpha=alpha[i], d=d[i], mass=p[f"m{k}"],
                          com=(p[f"cx{k}"], p[f"cy{k}"], p[f"cz{k}"]),
                          I=inertia(*(p[f"{name}{k}"] for name in ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"))),
                          name=f"link{k}"))
    return Robot("puma560-symbolic", [f"q{i}" for i in range(1, 7)], chain(links), gravity=(0, 0, -p["g"]))


def scara_alpha(a1, a2, d4, g=9.81):
    """Spong Ch. 3 SCARA: (a1, 0, 0, q1), (a2, 180, 0, q2), (0, 0, d3*, 0), (0, 0, d4, q4)."""
    return Robot("scara-alpha", ["q1", "q2", "d3", "q4"], chain([
        link("R", unit(4, 0), a=a1, name="link1"),
        link("R", unit(4, 1), a=a2, alpha=pi, name="link2"),
        link("P", unit(4, 2), name="link3"),
        link("R", unit(4, 3), d=d4, name="link4"),
    ]), gravity=(0, 0, -g))


def scara_negative_d(a1, a2, d4, g=9.81):
    """The SCARA with z up (seed Q4 b): alpha2 = 0, the slide's d = -d3 and d4 -> -d4."""
    return Robot("scara-negative-d", ["q1", "q2", "d3", "q4"], chain([
        link("R", unit(4, 0), a=a1, name="link1"),
        link("R", unit(4, 1), a=a2, name="link2"),
        link("P", unit(4, 2, -1.0), name="link3"),
        link("R", unit(4, 3), d=-d4, name="link4"),
    ]), gravity=(0, 0, -g))


def seed_q6_arm(l1, l2, l3, l4, l5, l6, g=9.81):
    """Seed Q6, corrected: (0, 90, l1, q1), (l2, 0, 0, q2), (l3, 0, 0, q3 + 90),
    (l4, -90, 0, q4 - 90), (l5, 90, -l4, q5 + 90), (l6, 0, 0, q6)."""
    rows = [(0, pi / 2, l1, 0), (l2, 0, 0, 0), (l3, 0, 0, pi / 2), (l4, -pi / 2, 0, -pi / 2),
            (l5, pi / 2, -l4, pi / 2), (l6, 0, 0, 0)]
    return Robot("seed-q6-arm", [f"q{i}" for i in range(1, 7)], chain([
        link("R", unit(6, i), a=a, alpha=al, d=d, theta=th, name=f"link{i + 1}") for i, (a, al, d, th) in enumerate(rows)
    ]), gravity=(0, 0, -g))


def seed_q1_arm(d1=0.5, a2=0.45, d2=0.15, a3=0.4, d6=0.1, g=9.81):
    """Seed Q1: Spong's elbow manipulator with spherical wrist (sec. 4.10) and a shoulder offset d2:
    (0, 90, d1), (a2, 0, d2), (a3, 90, 0), (0, -90, 0), (0, 90, 0), (0, 0, d6), every theta = q; no masses."""
    rows = [(0, pi / 2, d1), (a2, 0, d2), (a3, pi / 2, 0), (0, -pi / 2, 0), (0, pi / 2, 0), (0, 0, d6)]
    names = ["waist", "shoulder", "elbow", "wrist_roll", "wrist_pitch", "flange"]
    return Robot("seed-q1-arm", [f"q{i}" for i in range(1, 7)], chain([
        link("R", unit(6, i), a=a, alpha=al, d=d, name=names[i]) for i, (a, al, d) in enumerate(rows)
    ]), gravity=(0, 0, -g))


def spherical_wrist(d6, g=9.81):
    """Spong Ch. 3 spherical wrist: (0, -90, 0, q4), (0, 90, 0, q5), (0, 0, d6, q6)."""
    return Robot("spherical-wrist", ["q4", "q5", "q6"], chain([
        link("R", unit(3, 0), alpha=-pi / 2, name="link4"),
        link("R", unit(3, 1), alpha=pi / 2, name="link5"),
        link("R", unit(3, 2), d=d6, name="link6"),
    ]), gravity=(0, 0, -g))


def stanford(d1=0.412, d2=0.154, d6=0.263, theta3=-pi / 2, inch=INCH, g=9.81):
    """Corke's mdl_stanford.m (standard DH; Paul 1981 Tables 6.5-6.6): alpha = -90, 90, 0, -90, 90, 0,
    d = d1, d2, d3*, 0, 0, d6, theta3 = -90 on the slide; Jm with gear ratio 1. Link 5's izz is the
    spec's 0.0026 = ixx - iyy (0 published: no rigid body has moments 0.003, 0.0004, 0)."""
    alpha = [-pi / 2, pi / 2, 0, -pi / 2, pi / 2, 0]
    d = [d1, d2, 0, 0, 0, d6]
    theta = [0, 0, theta3, 0, 0, 0]
    m = [9.29, 5.01, 4.25, 1.08, 0.630, 0.51]
    r = [(0, 0.0175, -0.1105), (0, -1.054, 0), (0, 0, -6.447), (0, 0.092, -0.054), (0, 0.566, 0.003), (0, 0, 1.554)]
    I = [(0.276, 0.255, 0.071), (0.108, 0.018, 0.100), (2.51, 2.51, 0.006), (0.002, 0.001, 0.001),
         (0.003, 0.0004, 0.0026), (0.013, 0.013, 0.0003)]
    Jm = [0.953, 2.193, 0.782, 0.106, 0.097, 0.020]
    joints = "RRPRRR"
    return Robot("stanford", ["q1", "q2", "d3", "q4", "q5", "q6"], chain([
        link(joints[i], unit(6, i), alpha=alpha[i], d=d[i], theta=theta[i], mass=m[i], com=r[i], I=inertia(*I[i]),
             motor=Jm[i], name=f"link{i + 1}") for i in range(6)
    ]), gravity=(0, 0, -g))


def _cylinder(m, r, h, axis):
    """Uniform cylinder about its COM: m (3 r^2 + h^2)/12 across, m r^2 / 2 along ``axis``."""
    across, along = m * (3 * r**2 + h**2) / 12, m * r**2 / 2
    return inertia(*[along if k == axis else across for k in range(3)])


def ur5(d1=0.089159, a2=-0.425, a3=-0.39225, d4=0.10915, d5=0.09465, d6=0.0823, g=9.81):
    """UR's DH table, masses and COMs (CB3); cylinder inertias of UR's ROS description with the
    cylinder axis along y1, x2, x3, y4, y5, z6."""
    alpha = [pi / 2, 0, 0, pi / 2, -pi / 2, 0]
    a = [0, a2, a3, 0, 0, 0]
    d = [d1, 0, 0, d4, d5, d6]
    m = [3.7, 8.393, 2.275, 1.219, 1.219, 0.1879]
    r = [(0, -0.02561, 0.00193), (0.2125, 0, 0.11336), (0.15, 0, 0.0265), (0, -0.0018, 0.01634),
         (0, 0.0018, 0.01634), (0, 0, -0.001159)]
    cylinders = [(0.075, 0.178, 1), (0.06, 0.425, 0), (0.06, 0.39225, 0), (0.06, 0.095, 1), (0.06, 0.085, 1),
                 (0.0375, 0.0305, 2)]
    return Robot("ur5", [f"q{i}" for i in range(1, 7)], chain([
        link("R", unit(6, i), a=a[i], alpha=alpha[i], d=d[i], mass=m[i], com=r[i], I=_cylinder(m[i], *cylinders[i]))
        for i in range(6)
    ]), gravity=(0, 0, -g))


def elbow_arm(d1, a2, a3, d6, g=9.81):
    """tests/data/elbow-arm.yaml, Spong sec. 4.10: (0, 90, d1), (a2, 0, 0), (a3, 90, 0), (0, -90, 0),
    (0, 90, 0), (0, 0, d6), every theta = q."""
    rows = [(0, pi / 2, d1), (a2, 0, 0), (a3, pi / 2, 0), (0, -pi / 2, 0), (0, pi / 2, 0), (0, 0, d6)]
    return Robot("elbow-arm", [f"q{i}" for i in range(1, 7)], chain([
        link("R", unit(6, i), a=a, alpha=al, d=d) for i, (a, al, d) in enumerate(rows)
    ]), gravity=(0, 0, -g))


def skew_3r(g=9.81):
    """tests/data/skew-3r.yaml: (0.3, 60, 0.2), (1, 45, 0.1), (0.6, 0, 0)."""
    rows = [(0.3, pi / 3, 0.2), (1, pi / 4, 0.1), (0.6, 0, 0)]
    return Robot("skew-3r", ["q1", "q2", "q3"], chain([
        link("R", unit(3, i), a=a, alpha=al, d=d) for i, (a, al, d) in enumerate(rows)
    ]), gravity=(0, 0, -g))


BUILDERS = {
    "belt-2r": belt_2r, "cartesian-ppp": cartesian_ppp, "cylindrical": cylindrical, "five-bar": five_bar,
    "panda": panda, "planar-2r": planar_2r, "planar-3r": planar_3r, "puma560": puma560,
    "puma560-symbolic": puma560_symbolic, "scara-alpha": scara_alpha, "scara-negative-d": scara_negative_d,
    "seed-q1-arm": seed_q1_arm, "seed-q6-arm": seed_q6_arm, "spherical-wrist": spherical_wrist, "stanford": stanford, "ur5": ur5,
    "elbow-arm": elbow_arm, "skew-3r": skew_3r,
}
SHIPPED = sorted(name for name in BUILDERS if name not in ("elbow-arm", "skew-3r"))

# Typed sample values for every symbolic parameter (value null in the spec): lengths of a plausible
# arm, masses and inertias of physical bodies (positive, triangle inequality), unequal so that no
# coincidence hides an error.
_PUMA_SAMPLE = {"a2": 0.4318, "a3": 0.0203, "d3": 0.15005, "d4": 0.4318, "g": 9.81}
for _k, (_m, _c, _I) in enumerate([
        (2.1, (0.01, -0.02, 0.03), (0.40, 0.35, 0.30, 0.010, -0.020, 0.015)),
        (17.4, (-0.3638, 0.006, 0.2275), (0.13, 0.524, 0.539, 0.003, 0.002, -0.004)),
        (4.8, (-0.0203, -0.0141, 0.070), (0.066, 0.076, 0.0325, -0.001, 0.002, 0.0015)),
        (0.82, (0.002, 0.019, -0.003), (1.8e-3, 1.3e-3, 1.8e-3, 1e-4, -2e-4, 1.5e-4)),
        (0.34, (0.001, -0.002, 0.004), (0.3e-3, 0.4e-3, 0.3e-3, 2e-5, 1e-5, -3e-5)),
        (0.09, (0.003, 0.001, 0.032), (0.15e-3, 0.15e-3, 0.04e-3, 1e-6, -2e-6, 3e-6))], 1):
    _PUMA_SAMPLE.update({f"m{_k}": _m, f"cx{_k}": _c[0], f"cy{_k}": _c[1], f"cz{_k}": _c[2]})
    _PUMA_SAMPLE.update({f"{n}{_k}": v for n, v in zip(("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"), _I)})

SAMPLES = {
    "belt-2r": {"I1": 0.17, "I2": 0.08, "k": 3.5},
    "cartesian-ppp": {"l0": 0.45},
    "cylindrical": {"d1": 0.6},
    "five-bar": {"l1": 0.8, "l2": 0.55, "l3": 0.8, "l4": 0.55, "lc1": 0.35, "lc2": 0.3, "lc3": 0.42, "lc4": 0.2,
                 "m1": 1.4, "m2": 1.1, "m3": 0.7, "m4": 0.9, "I1": 0.075, "I2": 0.028, "I3": 0.037, "I4": 0.023,
                 "g": 9.81},
    "panda": {}, "planar-3r": {}, "puma560": {}, "seed-q1-arm": {}, "stanford": {}, "ur5": {}, "skew-3r": {},
    "planar-2r": {"l1": 0.9, "l2": 0.7, "lc1": 0.45, "lc2": 0.3, "m1": 1.2, "m2": 0.8, "I1": 0.081, "I2": 0.033,
                  "g": 9.81},
    "puma560-symbolic": _PUMA_SAMPLE,
    "scara-alpha": {"a1": 0.425, "a2": 0.375, "d4": 0.12},
    "scara-negative-d": {"a1": 0.425, "a2": 0.375, "d4": 0.12},
    "seed-q6-arm": {"l1": 0.5, "l2": 0.45, "l3": 0.35, "l4": 0.12, "l5": 0.08, "l6": 0.1},
    "spherical-wrist": {"d6": 0.15},
    "elbow-arm": {"d1": 0.5, "a2": 0.45, "a3": 0.4, "d6": 0.1},
}


def robot(name: str, **values) -> Robot:
    """The typed robot ``name`` with its sample values, then ``values`` ({parameter name: number})."""
    return BUILDERS[name](**{**SAMPLES[name], **{key: float(value) for key, value in values.items()}})
