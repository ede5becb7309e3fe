"""Generated C99 of a closed chain's fk: the passive coordinates for given actuated ones.

Written into robotspec.codegen.closed_c's source (its residual, constraint Jacobian, loop-joint senses and
the LU of J_p over the independent rows R):

- ``PREFIX_fk_newton(q_a, q_start, q)``: q_start with the actuated coordinates q_a, the passive ones by
  Newton's step dq_p = -J_p^-1 h (J_p square over R, factored with partial pivoting), halved while
  |h|_inf does not fall, until |h|_inf <= CLOSURE / 4 (60 steps, 20 halvings each at most): the assembly
  mode the start leads to, as robotspec.loops.assembly.close does. Returns 0 when |h|_inf <= 1e-12, 1 at a
  singular J_p, 2 when the loops do not close from there.
- ``PREFIX_fk(q_a, modes)``, where robotspec.loops.closed_form derives a closed form for fk with at most
  MAX_C_BRANCHES branches and quadric steps of two or three lengths: every branch of the plan evaluated in
  order (each root of a step's equation, the quadrics' two points; a branch is dropped where a root is not
  real, where a coordinate with limits falls outside them, an angle modulo 2 pi, and where an equation the
  step determines exceeds robotspec.loops.closed_form.CHECK), then as robotspec.loops.kinematics.closed_fk:
  kept when it closes the independent loop rows to BRANCH_MATCH, polished by PREFIX_fk_newton, kept when
  every loop joint's sense is positive (a true assembly), its angles wrapped into (-pi, pi], within the
  limits of the coordinates, and distinct from the modes before it (1e-7). Returns the count of modes
  written (rows of ``modes``, PREFIX_FK_MODES x n at most).

Limits on a joint whose value is not a coordinate (a coupled joint's) are not checked by the C.
"""

from __future__ import annotations

import math

import numpy as np

from robotspec.compile.straightline import ExpressionPrinter
from robotspec.kinematics.model import angle_coordinates
from robotspec.loops.assembly import CLOSURE, DISTINCT, MAX_ITERATIONS
from robotspec.loops.check import LoopStructure
from robotspec.loops.closed_form import CHECK, CLAMP, ClosedFormPlan
from robotspec.loops.kinematics import BRANCH_MATCH, coordinate_bounds, plan_of

MAX_C_BRANCHES = 256
"""PREFIX_fk is written when the plan's branches (the product of its steps' root counts) are at most this: its
two state arrays live on the stack."""

_NEWTON = '''
/* Newton on the passive coordinates from q_start (robotspec.codegen.closed_fk_c): 0 closed to {closure},
   1 at a singular J_p, 2 not closed */
int {P}_fk_newton(const double q_a[{m}], const double q_start[{n}], double q_out[{n}])
{{
    double q[{n}], trial[{n}], h[{rp}], ht[{rp}], J[{rn}], A[{rp}][{rp}], inv[{rp}], dx[{rp}], norm, tnorm, length;
    int perm[{rp}], i, k, halving;
    for (i = 0; i < {n}; ++i) q[i] = q_start[i];
    for (i = 0; i < {m}; ++i) q[{P}_actuated[i]] = q_a[i];
    {P}_residual(q, h);
    norm = {P}_largest(h);
    for (k = 0; k < {iterations} && norm > {closure} / 4; ++k) {{
        {P}_constraint_jacobian(q, J);
        if ({P}_lu_passive(J, A, perm, inv)) return 1;
        {P}_solve_passive(A, perm, inv, h, dx);
        length = 1.0;
        for (halving = 0; halving < 20; ++halving) {{
            for (i = 0; i < {n}; ++i) trial[i] = q[i];
            for (i = 0; i < {rp}; ++i) trial[{P}_passive[i]] -= length * dx[i];
            {P}_residual(trial, ht);
            tnorm = {P}_largest(ht);
            if (tnorm < norm || tnorm <= {closure} / 4) break;
            length /= 2;
        }}
        if (halving == 20) break;
        for (i = 0; i < {n}; ++i) q[i] = trial[i];
        for (i = 0; i < {rp}; ++i) h[i] = ht[i];
        norm = tnorm;
    }}
    if (!(norm <= {closure})) return 2;
    for (i = 0; i < {n}; ++i) q_out[i] = q[i];
    return 0;
}}
'''

_HELPERS = '''
static double {P}_largest(const double h[{rp}])
{{
    double largest = 0.0;
    int i;
    for (i = 0; i < {rp}; ++i) if (!(fabs(h[i]) <= largest)) largest = fabs(h[i]);
    return largest;
}}
'''

_MODES = '''
/* every assembly mode of the closed form (robotspec.codegen.closed_fk_c): the count written to modes */
int {P}_fk(const double q_a[{m}], double modes[{cap_n}])
{{
    double states[2][{cap}][{ns}];
    int count = 1, next, b, i, j, kept = 0, flip = 0;
    for (i = 0; i < {ns}; ++i) states[0][0][i] = NAN;
{inputs}
{steps}
    for (b = 0; b < count; ++b) {{
        double q[{n}], h[{rp}], polished[{n}];
        int fresh = 1;
        for (i = 0; i < {n}; ++i) q[i] = states[flip][b][i];
        {P}_residual(q, h);
        if (!({P}_largest(h) <= {branch_match})) continue;
        if ({P}_fk_newton(q_a, q, polished)) continue;
{sense}        for (i = 0; i < {n}; ++i) if ({P}_angle[i]) polished[i] = {P}_wrapped(polished[i]);
        for (i = 0; i < {n}; ++i)
            if ({P}_bounded[i] && !{P}_within(polished[i], {P}_low[i], {P}_high[i], {P}_angle[i])) fresh = 0;
        for (j = 0; j < kept && fresh; ++j) {{
            double far = 0.0;
            for (i = 0; i < {n}; ++i) {{
                double d = polished[i] - modes[j * {n} + i];
                if ({P}_angle[i]) d = {P}_wrapped(d);
                if (fabs(d) > far) far = fabs(d);
            }}
            if (!(far > {distinct})) fresh = 0;
        }}
        if (!fresh) continue;
        for (i = 0; i < {n}; ++i) modes[kept * {n} + i] = polished[i];
        ++kept;
    }}
    return kept;
}}
'''

_MODE_HELPERS = '''
static const int {P}_angle[{n}] = {{{angle}}};
static const int {P}_bounded[{n}] = {{{bounded}}};
static const double {P}_low[{n}] = {{{low}}}, {P}_high[{n}] = {{{high}}};

/* v in (-pi, pi] */
static double {P}_wrapped(double v)
{{
    double x = fmod({pi} - v, 2 * {pi});
    if (x < 0) x += 2 * {pi};
    return {pi} - x;
}}

/* v in [low, high] to 1e-9, an angle also after a turn either way */
static int {P}_within(double v, double low, double high, int angle)
{{
    int k;
    for (k = angle ? -1 : 0; k <= (angle ? 1 : 0); ++k) {{
        double w = v + 2 * {pi} * k;
        if (w >= low - 1e-9 && w <= high + 1e-9) return 1;
    }}
    return 0;
}}
'''


def _branches(plan: ClosedFormPlan) -> int:
    count = 1
    for step in plan.steps:
        count *= step.symbolic["roots"].rows if step.kind == "root" else 2
    return count


def c_plan(structure: LoopStructure) -> ClosedFormPlan | None:
    """The closed-form fk plan PREFIX_fk is written from, or None (module docstring's conditions)."""
    plan = plan_of(structure, "fk")
    if plan is None or any(step.symbolic is None for step in plan.steps):
        return None
    if any(step.kind == "quadric" and len(step.unknowns) not in (2, 3) for step in plan.steps):
        return None
    return plan if _branches(plan) <= MAX_C_BRANCHES else None


def _number(x: float) -> str:
    return repr(float(x)) if math.isfinite(x) else "0.0"


def _step_lines(step, column: dict, bounds: dict, P: str) -> list[str]:
    """The C of one step over the live branches (module docstring)."""
    state = ExpressionPrinter("c", {s: f"s[{column[s]}]" for s in column} |
                              {s: f"a{k}" for k, s in enumerate(step.clamped)})
    target = ExpressionPrinter("c", {s: f"t[{column[s]}]" for s in column})
    lines = ["    next = 0;", "    for (b = 0; b < count; ++b) {",
             "        const double *s = states[flip][b];"]
    if "arguments" in step.symbolic:
        for k, (argument, kind) in enumerate(zip(step.symbolic["arguments"], step.clamps)):
            lines.append(f"        double a{k} = {state(argument)};")
            if kind == "unit":
                lines.append(f"        if (fabs(a{k}) > 1 && fabs(a{k}) <= 1 + {CLAMP!r}) a{k} = copysign(1.0, a{k});")
            else:
                lines.append(f"        if (a{k} < 0 && a{k} >= -{CLAMP!r}) a{k} = 0.0;")
    if step.kind == "root":
        roots = list(step.symbolic["roots"])
        lines.append(f"        double values[{len(roots)}][1] = {{{', '.join('{' + state(r) + '}' for r in roots)}}};")
        lines.append(f"        for (j = 0; j < {len(roots)}; ++j) {{")
    else:
        lines += _quadric_lines(step, state)
        lines.append("        for (j = 0; j < 2; ++j) {")
    unknowns = list(step.unknowns)
    lines.append("            double *t = states[!flip][next];")
    finite = " || ".join(f"!isfinite(values[j][{k}])" for k in range(len(unknowns)))
    lines.append(f"            if ({finite}) continue;")
    for k, u in enumerate(unknowns):
        if u in bounds:
            low, high, angle = bounds[u]
            lines.append(f"            if (!{P}_within(values[j][{k}], {_number(low)}, {_number(high)}, {int(angle)})) "
                         "continue;")
    lines.append(f"            for (i = 0; i < {len(column)}; ++i) t[i] = s[i];")
    for k, u in enumerate(unknowns):
        lines.append(f"            t[{column[u]}] = values[j][{k}];")
    for e in step.symbolic.get("e", ()):
        lines.append(f"            if (!(fabs({target(e)}) <= {CHECK!r})) continue;")
    lines += ["            ++next;", "        }", "    }", "    flip = !flip;", "    count = next;"]
    return lines


def _quadric_lines(step, state) -> list[str]:
    """The two points where the step's k quadrics V^T Q V + b_i V + c_i = 0 meet (k = 2 or 3), as
    robotspec.loops.closed_form's _quadric_points: the differences' line V0 + t n, a quadratic in t."""
    k = len(step.unknowns)
    b, c, Q = step.symbolic["b"], step.symbolic["c"], step.Q
    lines = [f"        double B[{k}][{k}] = {{{', '.join('{' + ', '.join(state(b[i, j]) for j in range(k)) + '}' for i in range(k))}}};",
             f"        double C[{k}] = {{{', '.join(state(x) for x in c)}}};",
             f"        static const double Q[{k}][{k}] = {{{', '.join('{' + ', '.join(_number(Q[i, j]) for j in range(k)) + '}' for i in range(k))}}};",
             f"        double V0[{k}], nv[{k}], values[2][{k}], a2 = 0.0, a1 = 0.0, a0 = 0.0, disc, root, t1, t2;"]
    if k == 3:
        lines += ["        double L0[3], L1[3], r0 = C[0] - C[1], r1 = C[0] - C[2], g00, g01, g11, det, big, small, nn;",
                  "        for (i = 0; i < 3; ++i) { L0[i] = B[1][i] - B[0][i]; L1[i] = B[2][i] - B[0][i]; }",
                  "        g00 = L0[0] * L0[0] + L0[1] * L0[1] + L0[2] * L0[2];",
                  "        g01 = L0[0] * L1[0] + L0[1] * L1[1] + L0[2] * L1[2];",
                  "        g11 = L1[0] * L1[0] + L1[1] * L1[1] + L1[2] * L1[2];",
                  "        det = g00 * g11 - g01 * g01;",
                  "        big = 0.5 * (g00 + g11 + sqrt(fmax((g00 - g11) * (g00 - g11) + 4 * g01 * g01, 0.0)));",
                  "        small = big > 0 ? det / big : 0.0;     /* the squared singular values of [L0; L1] */",
                  "        if (!(small > 0) || !(sqrt(small) > 1e-12 * fmax(sqrt(big), 1.0))) continue;",
                  "        for (i = 0; i < 3; ++i) V0[i] = (L0[i] * (g11 * r0 - g01 * r1) + L1[i] * (g00 * r1 - g01 * r0)) / det;",
                  "        nv[0] = L0[1] * L1[2] - L0[2] * L1[1];",
                  "        nv[1] = L0[2] * L1[0] - L0[0] * L1[2];",
                  "        nv[2] = L0[0] * L1[1] - L0[1] * L1[0];",
                  "        nn = sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);",
                  "        for (i = 0; i < 3; ++i) nv[i] /= nn;"]
    else:
        lines += ["        double L0[2] = {B[1][0] - B[0][0], B[1][1] - B[0][1]}, r0 = C[0] - C[1], norm;",
                  "        norm = sqrt(L0[0] * L0[0] + L0[1] * L0[1]);",
                  "        if (!(norm > 1e-12 * fmax(norm, 1.0))) continue;",
                  "        for (i = 0; i < 2; ++i) V0[i] = L0[i] * r0 / (norm * norm);",
                  "        nv[0] = -L0[1] / norm;",
                  "        nv[1] = L0[0] / norm;"]
    lines += [f"        for (i = 0; i < {k}; ++i) {{",
              "            double Qn = 0.0, QV = 0.0;",
              f"            for (j = 0; j < {k}; ++j) {{ Qn += Q[i][j] * nv[j]; QV += Q[i][j] * V0[j]; }}",
              "            a2 += nv[i] * Qn;",
              "            a1 += 2 * V0[i] * Qn + B[0][i] * nv[i];",
              "            a0 += V0[i] * QV + B[0][i] * V0[i];",
              "        }",
              "        a0 += C[0];",
              "        disc = a1 * a1 - 4 * a2 * a0;",
              "        if (fabs(a2) <= 1e-14 || disc < 0) continue;",
              "        root = sqrt(disc);",
              "        t1 = (-a1 - copysign(root, a1)) / (2 * a2);",
              "        t2 = t1 != 0 ? a0 / (a2 * t1) : -a1 / a2;",
              f"        for (i = 0; i < {k}; ++i) {{ values[0][i] = V0[i] + t1 * nv[i]; values[1][i] = V0[i] + t2 * nv[i]; }}"]
    return lines


def needs_sense(structure: LoopStructure) -> bool:
    """Whether some loop joint's sense (robotspec.loops.constraints.joint_sense) depends on the coordinates:
    then PREFIX_loop_sense is generated and PREFIX_fk drops the spurious roots where it is not positive."""
    return any(e.free_symbols for e in structure.kernel.equations.sense)


def _sense_lines(structure: LoopStructure, P: str) -> str:
    if not needs_sense(structure):
        return ""
    joints = len(structure.spec.loops.joints)
    return (f"        {{\n            double sense[{joints}];\n            {P}_loop_sense(polished, sense);\n"
            f"            for (i = 0; i < {joints}; ++i) if (!(sense[i] > 0.5)) fresh = 0;\n        }}\n"
            "        if (!fresh) continue;\n")


def fk_c_text(structure: LoopStructure, P: str, names: dict) -> tuple[str, str]:
    """(source, prototypes) of PREFIX_fk_newton and, where c_plan has a plan, PREFIX_fk; ``names`` are
    robotspec.codegen.closed_c's template values (n, m, rp, rn)."""
    spec = structure.spec
    values = {**names, "closure": repr(CLOSURE), "iterations": MAX_ITERATIONS}
    source = _HELPERS.format(**values) + _NEWTON.format(**values)
    prototypes = [f"int {P}_fk_newton(const double q_a[{names['m']}], const double q_start[{names['n']}], "
                  f"double q[{names['n']}]);"]
    plan = c_plan(structure)
    if plan is None:
        return source, "\n".join(prototypes)
    cap = _branches(plan)
    symbols = list(plan.coordinates) + [s for s in plan.inputs if s not in set(plan.coordinates)]
    column = {s: k for k, s in enumerate(symbols)}
    bounds = coordinate_bounds(structure)
    angles = set(angle_coordinates(spec))
    steps = []
    for step in plan.steps:
        steps += _step_lines(step, column, bounds, P)
    inputs = [f"    states[0][0][{column[s]}] = q_a[{k}];" for k, s in enumerate(plan.inputs)]
    flags = {"angle": ", ".join(str(int(q in angles)) for q in spec.coordinates),
             "bounded": ", ".join(str(int(q in bounds)) for q in spec.coordinates),
             "low": ", ".join(_number(bounds[q][0]) if q in bounds else "0.0" for q in spec.coordinates),
             "high": ", ".join(_number(bounds[q][1]) if q in bounds else "0.0" for q in spec.coordinates),
             "pi": repr(np.pi)}
    source += _MODE_HELPERS.format(**values, **flags)
    source += _MODES.format(**values, cap=cap, cap_n=cap * spec.n, ns=len(symbols), inputs="\n".join(inputs),
                            steps="\n".join(steps), sense=_sense_lines(structure, P), branch_match=repr(BRANCH_MATCH),
                            distinct=repr(DISTINCT))
    prototypes.append(f"#define {P.upper()}_FK_MODES {cap}")
    prototypes.append(f"int {P}_fk(const double q_a[{names['m']}], double modes[{cap * spec.n}]);")
    return source, "\n".join(prototypes)
