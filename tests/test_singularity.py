"""Singularities (robotspec.singular.analysis, robotspec.algebra.factoring, robotspec.singular.naming) against
textbook results and independent numerics.

Textbook closed forms: Spong, Hutchinson & Vidyasagar (2006) sec. 4.10 for the
elbow manipulator with a spherical wrist, det J11 = a2 a3 s3 (a2 c2 + a3 c23),
det J22 = +/- s5; the planar 2R's det = l1 l2 s2; the Stanford arm's d3^2 s2 s5;
the SCARA's a1 a2 s2; the UR5's a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234). The
determinants and the rank drops are also checked with the oracle's Jacobian
(tests/reference.py from the robots typed in tests/robot_data.py), which shares
no code or data with robotspec: for every condition of every shipped spec, numpy's
SVD of the oracle's task rows has a lower rank at points on the condition (robotspec's
examples and points made from its solved roots at random other coordinates) and
the generic rank at points off it.
"""

import functools
import json

import numpy as np
import pytest
import sympy

import robot_data
from jacobian_support import oracle, ref, spec_path, values_for
from robotspec import load_spec, loads_spec, singularities
from robotspec.kinematics.structure import exact_spec, spherical_wrist
from robotspec.algebra.factoring import TrigRing, factor_trig, solve_for
from robotspec.algebra.trig import is_zero

q1, q2, q3, q5, a2, a3, d4, x = sympy.symbols("q1 q2 q3 q5 a2 a3 d4 x", real=True)


@functools.lru_cache(maxsize=None)
def analysis(name, numeric=False, overrides=()):
    return singularities(load_spec(spec_path(name)), dict(overrides), numeric)


def factors_of(expr):
    """The non-constant factors of a product, each up to sign."""
    return {f if not f.could_extract_minus_sign() else -f for f in sympy.Mul.make_args(expr) if not f.is_number}


def same_factors(found, expected) -> bool:
    """Each expected factor equals one found, up to a constant ratio (exact zero test)."""
    found = list(found)
    for e in expected:
        match = [f for f in found if is_zero(sympy.expand_trig(f * sympy.Symbol("k_e") - e * sympy.Symbol("k_f")))
                 or is_zero(f - e) or is_zero(f + e)]
        if not match:
            return False
        found.remove(match[0])
    return not found


def conditions(result):
    return {tuple(s.equations): s for s in result.singularities}


def check_values(result):
    spec = result.spec
    values = values_for(spec)
    values.update(result.check_values)
    if result.numeric:
        values.update(spec.parameter_values())
    return values


# ----------------------------------------------------------------------------
# trigonometric polynomials


def test_zero_test_is_exact():
    assert is_zero(sympy.sin(q2 + q3) - sympy.sin(q2) * sympy.cos(q3) - sympy.cos(q2) * sympy.sin(q3))
    assert is_zero(sympy.sin(q2) ** 2 + sympy.cos(q2) ** 2 - 1)
    assert is_zero((1 - sympy.cos(q2) ** 2) / sympy.sin(q2) - sympy.sin(q2))
    assert not is_zero(sympy.sin(q2) ** 2 - sympy.cos(q2) ** 2)
    assert not is_zero(sympy.Float(1e-17) * sympy.sin(q2))


def test_factoring_recovers_a_known_product():
    product = -3 * sympy.sin(q3) * (a2 * sympy.cos(q2) + a3 * sympy.cos(q2 + q3)) * sympy.cos(q5) ** 2 * a2
    expanded = sympy.expand(sympy.expand_trig(product))
    result = factor_trig(expanded)
    exprs = {f.expr: f.multiplicity for f in result.factors}
    assert exprs == {a2: 1, sympy.sin(q3): 1, a2 * sympy.cos(q2) + a3 * sympy.cos(q2 + q3): 1, sympy.cos(q5): 2}
    rebuilt = result.constant * sympy.Mul(*[f.expr ** f.multiplicity for f in result.factors])
    assert is_zero(rebuilt - product)
    assert {f.expr for f in factor_trig(sympy.sin(q2 + q3) * sympy.cos(q2 - q3) * 4).factors} == {
        sympy.sin(q2 + q3), sympy.cos(q2 - q3)}


@pytest.mark.parametrize("expr, variable", [
    (sympy.sin(q5), q5), (sympy.cos(q3), q3), (a3 * sympy.sin(q3) + d4 * sympy.cos(q3), q3),
    (a2 * sympy.cos(q2) + a3 * sympy.cos(q2 + q3) - d4 * sympy.sin(q2 + q3), q2),
    (a2 * sympy.cos(q2) + a3 * sympy.cos(q2 + q3) - d4 * sympy.sin(q2 + q3), q3),
    (sympy.cos(q3) - sympy.Rational(1, 2), q3), (x**2 - a2 * x - 1, x),
])
def test_roots_solve_their_factor(expr, variable):
    roots = solve_for(expr, variable)
    assert roots
    rng = np.random.default_rng(2)
    for _ in range(3):
        point = {s: sympy.Rational(int(rng.integers(20, 120)), 100) for s in (q2, q3, a2, a3, d4) if s != variable}
        for root in roots:
            value = sympy.N(expr.xreplace({**point, variable: root.xreplace(point)}), 30)
            assert abs(complex(value)) < 1e-20


def divides(factor, expr) -> bool:
    ring = TrigRing.of(factor, expr)
    return ring.divides(ring.polynomial(factor), ring.half_angle(ring.polynomial(expr)))


def test_no_real_root_and_divisibility():
    assert solve_for(2 + sympy.cos(q3), q3) == []
    assert divides(sympy.sin(q2), sympy.sin(2 * q2) * sympy.cos(q3))
    assert divides(sympy.cos(q2) + 1, sympy.sin(q2) ** 2 * sympy.cos(q3))
    assert not divides(sympy.cos(q2), sympy.sin(q2))
    assert not divides(sympy.sin(q2), sympy.cos(q2) - 1)  # shares q2 = 0, not q2 = pi


# ----------------------------------------------------------------------------
# spherical wrist


def test_spherical_wrist_proved():
    puma = spherical_wrist(load_spec(spec_path("puma560-symbolic")))
    assert puma.spherical and puma.anchor == 3 and puma.axes == ("z3", "z4", "z5")
    assert puma.center == (0, 0, sympy.Symbol("d4", real=True))
    assert spherical_wrist(load_spec(spec_path("spherical-wrist"))).spherical
    ur5 = spherical_wrist(load_spec(spec_path("ur5")))
    assert not ur5.spherical and "z5" in ur5.reason


def test_wrist_with_an_offset_is_spherical_only_without_it():
    text = """
        robotspec: 1
        name: offset-wrist
        convention: standard
        parameters: {e: null, d6: 0.1}
        links:
          - {joint: revolute, alpha: pi/2}
          - {joint: revolute, alpha: -pi/2, d: e}
          - {joint: revolute, d: d6}
    """
    spec = loads_spec(text.replace("\n        ", "\n"))
    wrist = spherical_wrist(spec)
    assert not wrist.spherical and "misses" in wrist.reason
    assert spherical_wrist(exact_spec(spec, {spec.symbol("e"): 0})[0]).spherical


# ----------------------------------------------------------------------------
# robots


def test_elbow_arm_matches_spong():
    result = analysis("elbow-arm")
    assert result.decoupled and result.method == "decoupled"
    assert same_factors(factors_of(result.blocks["arm"]) - {a2, a3},
                        [sympy.sin(q3), a2 * sympy.cos(q2) + a3 * sympy.cos(q2 + q3)])
    assert factors_of(result.blocks["wrist"]) == {sympy.sin(q5)}
    assert {p.factor for p in result.parameter_factors} == {a2, a3}
    assert {p.condition for p in result.parameter_factors} == {"a2 = 0", "a3 = 0"}
    names = {s.factor: (s.kind, s.name) for s in result.singularities}
    assert names == {sympy.sin(q3): ("arm", "elbow"), sympy.sin(q5): ("wrist", "wrist"),
                     a2 * sympy.cos(q2) + a3 * sympy.cos(q2 + q3): ("arm", "shoulder")}
    elbow = conditions(result)[(sympy.sin(q3),)]
    assert [s[q3] for s in elbow.solutions] == [0, sympy.pi]
    assert "stretched (q3 = 0)" in elbow.meaning and "folded back (q3 = pi)" in elbow.meaning
    assert "z3 (joint 4) and z5 (joint 6)" in conditions(result)[(sympy.sin(q5),)].meaning
    assert "the wrist centre lies on the axis z0 (joint 1)" in conditions(result)[
        (a2 * sympy.cos(q2) + a3 * sympy.cos(q2 + q3),)].meaning
    assert all(check.passed for check in result.checks)
    assert {check.name for check in result.checks} == {"J12 = 0", "det J = det J11 det J22", "end effector point"}


def test_puma560_symbolic_blocks():
    result = analysis("puma560-symbolic")
    expected = [a3 * sympy.sin(q3) + d4 * sympy.cos(q3),
                a2 * sympy.cos(q2) + a3 * sympy.cos(q2 + q3) - d4 * sympy.sin(q2 + q3)]
    assert same_factors(factors_of(result.blocks["arm"]) - {a2}, expected)
    assert factors_of(result.blocks["wrist"]) == {sympy.sin(q5)}
    assert [s.name for s in result.singularities] == ["elbow", "shoulder", "wrist"]
    shoulder = result.singularities[1]
    assert "plane through the axis z0 (joint 1) parallel to the axis z1 (joint 2)" in shoulder.meaning


def test_puma560_numeric_has_the_same_conditions():
    symbolic, numeric = analysis("puma560-symbolic"), analysis("puma560", True)
    assert [s.name for s in numeric.singularities] == [s.name for s in symbolic.singularities]
    values = load_spec(spec_path("puma560")).parameter_values()
    for s, t in zip(symbolic.singularities, numeric.singularities):
        ratio = [sympy.N(s.factor.xreplace({**values, q2: 0.3, q3: 0.4, q5: 0.5}) /
                         t.factor.xreplace({q2: 0.3, q3: 0.4, q5: 0.5})),
                 sympy.N(s.factor.xreplace({**values, q2: -1.1, q3: 2.0, q5: -0.7}) /
                         t.factor.xreplace({q2: -1.1, q3: 2.0, q5: -0.7}))]
        assert float(ratio[0]) == pytest.approx(float(ratio[1]), rel=1e-9)
    elbow = numeric.singularities[0]
    assert [round(float(s[q3]), 6) for s in elbow.solutions] == [round(np.arctan2(-0.4318, 0.0203), 6),
                                                                 round(np.arctan2(0.4318, -0.0203), 6)]


@pytest.mark.parametrize("name", ["elbow-arm", "puma560-symbolic", "stanford", "ur5", "seed-q6-arm"])
def test_determinant_equals_reference(name):
    result = analysis(name)
    spec = result.spec
    values = check_values(result)
    robot = oracle(spec, values)
    determinant = sympy.lambdify(spec.coordinates, result.determinant.xreplace(values), "numpy")
    rng = np.random.default_rng(4)
    for _ in range(3):
        q = rng.uniform(-np.pi, np.pi, spec.n)
        q[[k for k, c in enumerate(spec.coordinates) if c.name.startswith("d")]] = rng.uniform(0.2, 1.0)
        # det J does not depend on the reference point: compare with the end effector's
        assert float(determinant(*q)) == pytest.approx(np.linalg.det(robot.jacobian(q)),
                                                       rel=1e-9, abs=1e-12)


def test_numeric_checks_state_their_bound_and_keep_the_number():
    """The detail does not change with rounding: it names the bound met; the number found
    is in the JSON (robotspec.render.singular) and is the determinant's real agreement."""
    from robotspec.render.singular import render_singular

    result = analysis("puma560-symbolic")
    numeric = [c for c in result.checks if c.difference is not None]
    assert {c.name for c in numeric} == {"det J = det J11 det J22", "end effector point"}
    for check in numeric:
        assert check.passed and 0 <= check.difference < 1e-9
        assert "they agree to 1e-09" in check.detail and "e-1" not in check.detail
    document = json.loads(render_singular(result, "json"))
    by_name = {c["name"]: c for c in document["checks"]}
    assert by_name["det J = det J11 det J22"]["largest_difference"] < 1e-9
    assert "largest_difference" not in by_name["J12 = 0"]  # an exact proof, no number


def test_planar_2r():
    result = analysis("planar-2r")
    l1, l2 = result.spec.symbol("l1"), result.spec.symbol("l2")
    assert result.task_rows == ("vx", "vy")
    assert is_zero(result.determinant - l1 * l2 * sympy.sin(q2))
    (elbow,) = result.singularities
    assert elbow.factor == sympy.sin(q2) and elbow.name == "elbow"
    assert [s[q2] for s in elbow.solutions] == [0, sympy.pi]
    assert "stretched (q2 = 0) or folded back (q2 = pi)" in elbow.meaning


@pytest.mark.parametrize("name", ["scara-alpha", "scara-negative-d"])
def test_scara(name):
    result = analysis(name)
    assert result.task_rows == ("vx", "vy", "vz", "wz")
    assert [(s.factor, s.name) for s in result.singularities] == [(sympy.sin(q2), "elbow")]


def test_cartesian_ppp_has_no_singularity_and_says_so():
    result = analysis("cartesian-ppp")
    assert result.singularities == () and result.determinant.is_number and result.determinant != 0
    assert any("no singular configuration" in note for note in result.notes)


def test_stanford():
    result = analysis("stanford")
    d3 = result.spec.symbol("d3")
    assert result.decoupled
    assert factors_of(result.blocks["arm"]) == {d3**2, sympy.sin(q2)}
    assert {s.factor: s.name for s in result.singularities} == {d3: "other", sympy.sin(q2): "shoulder",
                                                              sympy.sin(q5): "wrist"}
    assert "axis z1 (joint 2)" in conditions(result)[(d3,)].meaning


def test_ur5():
    result = analysis("ur5")
    assert not result.decoupled and result.method == "determinant"
    q4 = result.spec.coordinates[3]
    d5 = result.spec.symbol("d5")
    names = {s.factor: s.name for s in result.singularities}
    assert names == {sympy.sin(q3): "elbow", sympy.sin(q5): "wrist",
                     a2 * sympy.cos(q2) + a3 * sympy.cos(q2 + q3) + d5 * sympy.sin(q2 + q3 + q4): "shoulder"}


def test_irrational_twists_stay_exact():
    result = analysis("skew-3r")  # cos(pi/4) = sqrt(2)/2: the ring's coefficients are Q(sqrt 2, sqrt 3)
    (condition,) = result.singularities
    assert condition.solutions is not None and any(r.has(sympy.acos) for s in condition.solutions for r in s.values())
    assert condition.verified


@pytest.mark.parametrize("phase, closed", [("0", True), ("pi/2", False)])
def test_geared_arm_roots_closed_form_or_numeric(write_spec, phase, closed):
    """One coordinate drives both joints (theta2 = 2u + phase): x' = -s - sin(3u + phase) ...
    phase 0 gives -s (12 c^2 - 1)/2, solved by acos; pi/2 a cubic in c mixed with s, found numerically."""
    path = write_spec(f"""
        robotspec: 1
        name: geared
        convention: standard
        coordinates: [u]
        links:
          - {{joint: revolute, theta: u, a: 1}}
          - {{joint: revolute, theta: 2*u + {phase}, a: 1/2}}
    """)
    result = singularities(load_spec(path))
    assert result.task_rows == ("vx",)
    assert all(s.verified for s in result.singularities)
    u = result.spec.coordinates[0]
    if closed:
        (quadratic,) = [s for s in result.singularities if s.factor != sympy.sin(u)]
        cosines = sorted(float(sympy.cos(s[u])) for s in quadratic.solutions)
        assert cosines == pytest.approx([-(3 ** 0.5) / 6] * 2 + [3 ** 0.5 / 6] * 2)
    else:
        (cubic,) = result.singularities
        assert cubic.solutions is None and len(cubic.examples) == 1


def test_angles_in_radians_stay_exact(cli, write_spec):
    """Twists and offsets in plain radians (cos 0.5 is not algebraic) are kept as symbols,
    then put back; the results are checked against the reference Jacobian's rank."""
    path = write_spec("""
        robotspec: 1
        name: radians
        convention: standard
        links:
          - {joint: revolute, a: 0.3, alpha: 0.5, d: 0.2}
          - {joint: revolute, a: 1, alpha: 1.2, theta: q2 + 0.3}
          - {joint: revolute, a: 0.6}
    """)
    result = singularities(load_spec(path))
    assert result.singularities and all(s.verified for s in result.singularities)
    assert any("alpha[1] = 0.5" in note and "theta[2] = 0.3" in note for note in result.notes)
    robot = ref.SerialRobot([ref.SerialLink("R", a=0.3, alpha=0.5, d=0.2), ref.SerialLink("R", a=1, alpha=1.2, theta=0.3),
                             ref.SerialLink("R", a=0.6)])  # the spec above, typed
    for s in result.singularities:
        for example in s.examples:
            q = [float(example.configuration[c]) for c in result.spec.coordinates]
            assert np.linalg.matrix_rank(ref.jacobian_geometric(robot, q)[:3], tol=1e-8) == 2
    document = cli("singular", path, "-f", "json").stdout
    assert "_alpha" not in document and "_theta" not in document


def test_panda_by_minors():
    result = analysis("panda")
    assert result.method == "minors" and result.determinant is None and len(result.minors) == 7
    firsts = {s.equations[0] for s in result.singularities}
    assert {sympy.sin(q2), sympy.cos(sympy.Symbol("q5", real=True))} <= firsts
    assert all(len(s.equations) == 2 for s in result.singularities)
    assert any("Cauchy-Binet" in note for note in result.notes)


# ----------------------------------------------------------------------------
# every condition of every robot: lower rank at its examples, by robotspec and by the reference


SERIAL = ["elbow-arm", "puma560-symbolic", "stanford", "ur5", "seed-q6-arm", "panda", "planar-2r", "planar-3r",
          "scara-alpha", "cylindrical", "spherical-wrist", "skew-3r"]


@pytest.mark.parametrize("name", SERIAL + ["scara-negative-d", "five-bar", "belt-2r", "coupled"])
def test_every_condition_verified(name):
    result = analysis(name)
    for s in result.singularities:
        assert s.examples and s.verified, s
        for example in s.examples:
            assert example.rank < result.generic_rank == example.nearby_rank


ORACLE = robot_data.SHIPPED + ["elbow-arm", "skew-3r"]


class OracleJacobian:
    """The oracle's Jacobian at the analysis's reference point (``offset`` in frame ``anchor``,
    carried by link ``body``: the wrist centre, the end effector, ...); the rank does not depend
    on the point when J is square, the task rows do when it is not."""

    def __init__(self, robot, point, values):
        self.robot, self.body, self.anchor = robot, point.body, point.anchor
        self.offset = np.array([float(sympy.sympify(x).xreplace(values)) for x in point.offset])

    def __call__(self, q):
        q = np.asarray(q, dtype=float)
        H = self.robot.base if self.anchor == 0 else self.robot.frames(q)[self.anchor - 1]
        return self.robot.jacobian(q, link=self.body, point=H[:3, :3] @ self.offset + H[:3, 3])


def oracle_rank(jacobian, q, rows):
    """Numeric rank of the oracle's task rows at q: singular values above 1e-8 of the largest."""
    sigma = np.linalg.svd(jacobian(q)[list(rows)], compute_uv=False)
    return int(np.sum(sigma > 1e-8 * sigma[0]))


def oracle_task_rows(jacobian, robot, rng):
    """The first rows (vx vy vz wx wy wz) that raise the rank at a random configuration."""
    J = jacobian(random_configuration(robot, rng))
    rows = []
    for r in range(6):
        if np.linalg.matrix_rank(J[rows + [r]], tol=1e-9) > len(rows):
            rows.append(r)
    return rows


def random_configuration(robot, rng):
    q = rng.uniform(-np.pi, np.pi, robot.n)
    slides = [k for k, name in enumerate(robot.coordinates) if name.startswith("d")]
    q[slides] = rng.uniform(0.2, 1.0, len(slides))
    return q


def points_on(condition, spec, values, rng, draws=3):
    """Configurations on a condition: robotspec's examples, and each solved root at random other coordinates."""
    points = [example.configuration for example in condition.examples]
    for solution in condition.solutions or ():
        for _ in range(draws):
            at = {q: sympy.Float(x) for q, x in zip(spec.coordinates, rng.uniform(-np.pi, np.pi, spec.n))}
            at.update({q: sympy.Float(x) for q, x in zip(spec.coordinates, rng.uniform(0.2, 1.0, spec.n))
                       if q.name.startswith("d")})
            at.update({q: root.xreplace(values).xreplace(at) for q, root in solution.items()})
            points.append(at)
    return points


@pytest.mark.parametrize("name", ORACLE)
def test_rank_drops_on_every_condition_by_the_oracle(name):
    """On each condition the oracle's task Jacobian loses rank; off it (robotspec's nearby point and
    random configurations) it has the generic rank. Task rows and generic rank are the oracle's own."""
    result = analysis(name)
    spec = result.spec
    values = check_values(result)
    robot = oracle(spec, values)
    jacobian = OracleJacobian(robot, result.point, values)
    rng = np.random.default_rng(17)
    rows = oracle_task_rows(jacobian, robot, rng)
    assert tuple(("vx", "vy", "vz", "wx", "wy", "wz")[r] for r in rows) == result.task_rows
    assert len(rows) == result.generic_rank
    conditions_met = [sympy.lambdify(spec.coordinates, sympy.Matrix(s.equations).xreplace(values), "numpy")
                      for s in result.singularities]
    for s, met in zip(result.singularities, conditions_met):
        for point in points_on(s, spec, values, rng):
            q = [float(sympy.N(point[c], 30)) for c in spec.coordinates]
            assert np.allclose(np.array(met(*q), dtype=float), 0, atol=1e-9), (s.name, point)
            assert oracle_rank(jacobian, q, rows) < len(rows), (s.name, point)
        for example in s.examples:
            q = [float(sympy.N(example.configuration[c], 30)) for c in spec.coordinates]
            assert example.rank == oracle_rank(jacobian, q, rows), (s.name, "the reported rank")
            nearby = [float(sympy.N(example.nearby[c], 30)) for c in spec.coordinates]
            assert example.nearby_rank == oracle_rank(jacobian, nearby, rows) == len(rows), (s.name, "nearby")
    for _ in range(5):
        q = random_configuration(robot, rng)
        assert oracle_rank(jacobian, q, rows) == len(rows)
        assert all(np.abs(np.array(met(*q), dtype=float)).max() > 1e-6 for met in conditions_met)


def test_the_rank_check_sees_a_missing_condition():
    """The oracle finds the PUMA's wrist singularity (q5 = 0): had robotspec missed it, a point there would
    be reported full rank; it is not."""
    robot = oracle(load_spec(spec_path("puma560")))
    jacobian = robot.jacobian
    assert oracle_rank(jacobian, [0.3, -0.4, 0.7, 0.2, 0.0, 0.5], range(6)) == 5
    assert oracle_rank(jacobian, [0.3, -0.4, 0.7, 0.2, 0.4, 0.5], range(6)) == 6


# ----------------------------------------------------------------------------
# command


def test_singular_command_json_schema(cli):
    out = cli("singular", spec_path("elbow-arm"), "-f", "json")
    assert out.status == 0
    document = json.loads(out.stdout)
    assert document["command"] == "singular"
    assert document["wrist"]["spherical"] is True and document["wrist"]["joints"] == ["wrist_roll", "wrist_pitch",
                                                                                     "flange"]
    assert document["wrist"]["center"] == {"frame": 3, "position": [0, 0, 0]}
    assert set(document["blocks"]) == {"arm", "wrist"}
    assert document["task_rows"] == ["vx", "vy", "vz", "wx", "wy", "wz"]
    assert document["parameter_factors"] == [{"condition": "a2 = 0", "factor": "a2"},
                                             {"condition": "a3 = 0", "factor": "a3"}]
    for s in document["singularities"]:
        assert set(s) >= {"kind", "name", "factor", "solutions", "meaning", "verified"}
        assert set(s["verified"]) >= {"example", "rank", "generic_rank"}
        assert s["verified"]["rank"] < s["verified"]["generic_rank"]
    again = cli("singular", spec_path("elbow-arm"), "-f", "json")
    assert again.stdout == out.stdout


def test_singular_command_set_and_numeric(cli, tmp_path):
    out = cli("singular", spec_path("puma560-symbolic"), "--set", "a3=0", "-f", "json")
    document = json.loads(out.stdout)
    assert document["set"] == {"a3": 0}
    assert {s["name"]: s["factor"] for s in document["singularities"]}["elbow"] == "cos(q3)"
    target = tmp_path / "puma.md"
    out = cli("singular", spec_path("puma560"), "--numeric", "-f", "markdown", "-o", target)
    assert out.status == 0 and out.stdout == "" and "## Singularities" in target.read_text()
    for fmt in ("text", "latex"):
        out = cli("singular", spec_path("planar-2r"), "-f", fmt)
        assert out.status == 0 and "stretched" in out.stdout
    assert cli("singular", spec_path("planar-2r"), "--set", "nope=1").status == 2


def test_half_angles_are_refused_clearly(cli, write_spec):
    path = write_spec("""
        robotspec: 1
        name: half
        convention: standard
        coordinates: [u]
        links:
          - {joint: revolute, theta: u, a: 1, alpha: u/2}
          - {joint: revolute, theta: u, a: 1}
    """)
    out = cli("singular", path)
    assert out.status == 2 and "not a polynomial in the sines and cosines" in out.stderr


def test_moving_origin_constant_angle_is_a_number():
    """Issue 18: a moving origin's constant yaw (0.3 beside q1) was taken for a non-polynomial
    cos(3/10). Typed: planar, p = 0.5 (c1, s1) + 0.4 (cos A, sin A) with A = 2 q1 + q2 + 0.3, so
    det [dp/dq1 dp/dq2] = 0.2 sin(A - q1) = 0.2 sin(q1 + q2 + 0.3); rank 1 exactly there."""
    spec = loads_spec("robotspec: 1\nname: mo2\ncoordinates: [q1, q2]\ntool: {xyz: [0.4, 0, 0]}\nlinks:\n"
                      "  - {joint: revolute, axis: [0, 0, 1], value: q1}\n"
                      "  - {joint: revolute, axis: [0, 0, 1], origin: {xyz: [0.5, 0, 0], rpy: [0, 0, 0.3 + q1]}, "
                      "value: q2}\n", "mo2.yaml")
    result = singularities(spec)
    u, v = spec.coordinates
    for point in ((0.2, -0.4), (1.0, 2.5)):
        at = dict(zip((u, v), point))
        assert float(result.determinant.subs(at)) == pytest.approx(0.2 * np.sin(point[0] + point[1] + 0.3), abs=1e-12)
    assert len(result.singularities) == 1 and result.singularities[0].verified
    for example in result.singularities[0].examples:
        angle = float(example.configuration[u] + example.configuration[v]) + 0.3
        assert abs(np.sin(angle)) < 1e-9


@pytest.mark.parametrize("name", ["general-arm", "general-tree"])
def test_singular_stops_at_its_budget_naming_the_numeric_alternative(name):
    """Issue 18: singular ran for more than 10 minutes on these 4- and 6-joint specs (factoring
    the determinant); now the CLI stops at --budget (CPU seconds) with the stage it was in and the
    numeric commands that answer instead, exit 2, no traceback (a real subprocess: the timer is
    the process's)."""
    import subprocess
    import sys
    from conftest import ROOT
    path = ROOT / "tests" / "data" / f"{name}.yaml"
    done = subprocess.run([sys.executable, "-m", "robotspec", "singular", str(path), "--budget", "3"],
                          capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert done.returncode == 2, done.stderr[-2000:]
    assert "Traceback" not in done.stderr
    message = done.stderr.strip().splitlines()[-1]
    assert message.startswith(f"robotspec: error: singular of {name}") and "budget of 3 s of CPU time while" in message
    assert f"robotspec jacobian {path} --at Q --measures" in message and "robotspec sweep" in message


def test_budget_must_be_a_number_of_seconds(cli):
    from conftest import SPECS
    out = cli("singular", SPECS / "planar-2r.yaml", "--budget", "-1")
    assert out.status == 2 and "--budget -1 is not a number of seconds >= 0" in out.stderr
