"""Generated C99 of a closed chain: its loop kernels, the tree's dynamics and the projected dynamics.

``codegen --lang c`` of a spec with loops writes, with every parameter baked
(robotspec.codegen.generate's printer and shared subexpressions):

- ``PREFIX_residual(q, out)``: h(q) over the independent loop rows (R = n - m of them);
- ``PREFIX_constraint_jacobian(q, out)``: J = dh/dq over those rows (R x n, row-major);
- ``PREFIX_gamma(q, qd, out)``: gamma = (d/dq (J qd)) qd over those rows;
- the tree's ``PREFIX_M(q)``, ``PREFIX_g(q)`` and ``PREFIX_tau(q, qd, qdd)`` (every coordinate free);
- ``PREFIX_closed_dynamics(q, qd_a, qdd_a, S, D, c, g, tau)``: at the assembled q (every coordinate),
  S = [I; -J_p^{-1} J_a] (n x m, actuated rows first as in robotspec.loops.dynamics), qd = S qd_a,
  s_p = -J_p^{-1} gamma(q, qd), D_a = S^T M S, c_a = S^T (tau_tree(q, qd, s) - g), g_a = S^T g and, when
  qdd_a is not NULL, tau_a = D_a qdd_a + c_a + g_a (= S^T tau_tree(q, qd, S qdd_a + s)). Any output pointer may
  be NULL. J_p is solved by Gaussian elimination with partial pivoting; the function returns 1 without
  writing when a pivot falls below 1e-12 of J_p's largest entry (a direct singularity), else 0.

c_a holds every velocity-dependent force of the tree's tau (robotspec.codegen.generate: damping, friction,
springs too), as the NumPy module's c does through its bias b = C qd + g. fk (Gauss-Newton with a
pseudo-inverse) is written in NumPy only.
"""

from __future__ import annotations

import sympy

from robotspec.codegen.generate import c_prefix, code_model, render
from robotspec.dynamics.joint_frames import velocity_symbols
from robotspec.loops.check import LoopStructure
from robotspec.loops.constraints import velocity_product

C_FUNCTIONS = ("residual", "constraint_jacobian", "gamma", "M", "g", "tau", "closed_dynamics")
SINGULAR_PIVOT = 1e-12

_TEMPLATE = r'''
/* closed-chain dynamics in the actuated coordinates (robotspec.codegen.closed_c) */
static const int {P}_actuated[{m}] = {{{actuated}}};
static const int {P}_passive[{rp}] = {{{passive}}};

/* J_p X = B in place (B's first `columns` columns) by Gaussian elimination with partial pivoting;
   1 when a pivot is below {singular} of J_p's largest entry (a direct singularity), else 0 */
static int {P}_solve_passive(const double J[{rn}], double B[{rp}][{m}], int columns)
{{
    double A[{rp}][{rp}], largest = 0.0;
    int i, j, k;
    for (i = 0; i < {rp}; ++i)
        for (j = 0; j < {rp}; ++j) {{
            A[i][j] = J[i * {n} + {P}_passive[j]];
            if (fabs(A[i][j]) > largest) largest = fabs(A[i][j]);
        }}
    for (k = 0; k < {rp}; ++k) {{
        int pivot = k;
        for (i = k + 1; i < {rp}; ++i) if (fabs(A[i][k]) > fabs(A[pivot][k])) pivot = i;
        if (!(fabs(A[pivot][k]) > {singular} * largest)) return 1;
        if (pivot != k) {{
            for (j = 0; j < {rp}; ++j) {{ double t = A[k][j]; A[k][j] = A[pivot][j]; A[pivot][j] = t; }}
            for (j = 0; j < columns; ++j) {{ double t = B[k][j]; B[k][j] = B[pivot][j]; B[pivot][j] = t; }}
        }}
        for (i = k + 1; i < {rp}; ++i) {{
            double f = A[i][k] / A[k][k];
            for (j = k; j < {rp}; ++j) A[i][j] -= f * A[k][j];
            for (j = 0; j < columns; ++j) B[i][j] -= f * B[k][j];
        }}
    }}
    for (k = {rp} - 1; k >= 0; --k)
        for (j = 0; j < columns; ++j) {{
            double x = B[k][j];
            for (i = k + 1; i < {rp}; ++i) x -= A[k][i] * B[i][j];
            B[k][j] = x / A[k][k];
        }}
    return 0;
}}

int {P}_closed_dynamics(const double q[{n}], const double qd_a[{m}], const double qdd_a[{m}],
                        double S_out[{nm}], double D_out[{mm}], double c_out[{m}], double g_out[{m}],
                        double tau_out[{m}])
{{
    double J[{rn}], B[{rp}][{m}], S[{n}][{m}], qd[{n}], s[{n}], gamma[{rp}];
    double Mt[{nn}], gt[{n}], tt[{n}], MS[{n}][{m}], Da[{m}][{m}], ca[{m}], ga[{m}];
    int i, j, k;
    {P}_constraint_jacobian(q, J);
    for (i = 0; i < {rp}; ++i) for (j = 0; j < {m}; ++j) B[i][j] = -J[i * {n} + {P}_actuated[j]];
    if ({P}_solve_passive(J, B, {m})) return 1;
    for (i = 0; i < {n}; ++i) for (j = 0; j < {m}; ++j) S[i][j] = 0.0;
    for (j = 0; j < {m}; ++j) S[{P}_actuated[j]][j] = 1.0;
    for (i = 0; i < {rp}; ++i) for (j = 0; j < {m}; ++j) S[{P}_passive[i]][j] = B[i][j];
    for (i = 0; i < {n}; ++i) {{
        qd[i] = 0.0;
        for (j = 0; j < {m}; ++j) qd[i] += S[i][j] * qd_a[j];
        s[i] = 0.0;
    }}
    {P}_gamma(q, qd, gamma);                      /* s_p = -J_p^-1 gamma(q, qd) */
    for (i = 0; i < {rp}; ++i) B[i][0] = -gamma[i];
    if ({P}_solve_passive(J, B, 1)) return 1;
    for (i = 0; i < {rp}; ++i) s[{P}_passive[i]] = B[i][0];
    {P}_M(q, Mt);
    {P}_g(q, gt);
    {P}_tau(q, qd, s, tt);                        /* D s + C qd + g (+ the drives' forces) */
    for (i = 0; i < {n}; ++i) for (j = 0; j < {m}; ++j) {{
        MS[i][j] = 0.0;
        for (k = 0; k < {n}; ++k) MS[i][j] += Mt[i * {n} + k] * S[k][j];
    }}
    for (i = 0; i < {m}; ++i) {{
        ca[i] = 0.0;
        ga[i] = 0.0;
        for (k = 0; k < {n}; ++k) {{
            ca[i] += S[k][i] * (tt[k] - gt[k]);
            ga[i] += S[k][i] * gt[k];
        }}
        for (j = 0; j < {m}; ++j) {{
            Da[i][j] = 0.0;
            for (k = 0; k < {n}; ++k) Da[i][j] += S[k][i] * MS[k][j];
        }}
    }}
    if (S_out) for (i = 0; i < {n}; ++i) for (j = 0; j < {m}; ++j) S_out[i * {m} + j] = S[i][j];
    if (D_out) for (i = 0; i < {m}; ++i) for (j = 0; j < {m}; ++j) D_out[i * {m} + j] = Da[i][j];
    if (c_out) for (i = 0; i < {m}; ++i) c_out[i] = ca[i];
    if (g_out) for (i = 0; i < {m}; ++i) g_out[i] = ga[i];
    if (tau_out && qdd_a) for (i = 0; i < {m}; ++i) {{
        double x = ca[i] + ga[i];
        for (j = 0; j < {m}; ++j) x += Da[i][j] * qdd_a[j];
        tau_out[i] = x;
    }}
    return 0;
}}
'''


_PROTOTYPE = '''
/*
 * The closed chain's dynamics in its actuated coordinates at the assembled q (every coordinate,
 * spec order): S (n x m), D_a (m x m), c_a, g_a and, when qdd_a is not NULL, tau_a (robotspec.codegen.closed_c).
 * Outputs may be NULL. Returns 1 (nothing written) at a direct singularity (J_p singular), else 0.
 * Actuated coordinates: {actuated}; passive: {passive}.
 */
int {P}_closed_dynamics(const double q[{n}], const double qd_a[{m}], const double qdd_a[{m}],
                        double S_out[{nm}], double D_out[{mm}], double c_out[{m}], double g_out[{m}],
                        double tau_out[{m}]);
'''


def closed_c_files(structure: LoopStructure, header_name: str | None = None, prefix: str | None = None) -> dict:
    """{"header", "source"} (or {"source"} alone without ``header_name``) of the module docstring's functions."""
    spec = structure.spec
    equations = structure.kernel.equations
    rows = list(structure.rows)
    gamma, rates = velocity_product(equations)
    rename = dict(zip(rates, velocity_symbols(spec)))
    matrices = {"residual": sympy.ImmutableMatrix([equations.h[r] for r in rows]),
                "constraint_jacobian": sympy.ImmutableMatrix([list(equations.J.row(r)) for r in rows]),
                "gamma": sympy.ImmutableMatrix([gamma[r] for r in rows]).xreplace(rename)}
    overrides = {p.name: structure.values[p.symbol] for p in spec.parameters}
    model = code_model(spec, ("M", "g", "tau"), "baked", overrides, matrices=matrices)
    files = render(model, "c", header_name, prefix)
    P = c_prefix(model, prefix)
    n, m = spec.n, len(equations.actuated)
    names = {"P": P, "n": n, "m": m, "rp": len(rows), "nm": n * m, "mm": m * m, "rn": len(rows) * n,
             "nn": n * n, "singular": repr(SINGULAR_PIVOT),
             "actuated": ", ".join(map(str, equations.actuated)), "passive": ", ".join(map(str, equations.passive))}
    prototype = _PROTOTYPE.format(**{**names, "actuated": ", ".join(spec.coordinates[i].name for i in equations.actuated),
                                     "passive": ", ".join(spec.coordinates[i].name for i in equations.passive)})
    body = _TEMPLATE.format(**names)
    if "header" in files:
        guard_end = files["header"].rindex("#endif")
        files["header"] = files["header"][:guard_end] + prototype.lstrip("\n") + "\n" + files["header"][guard_end:]
        files["source"] += body
    else:
        source = files["source"]
        guard_end = source.index("#endif")
        files["source"] = source[:guard_end] + prototype.lstrip("\n") + "\n" + source[guard_end:] + body
    return files
