"""Generated C99 of a closed chain: its loop kernels, the tree's dynamics, the projected dynamics and fk.

``codegen --lang c`` of a spec with loops writes, with every parameter baked
(robotspec.codegen.generate's printer and shared subexpressions), for ``--what dynamics``, ``fk`` or ``all``
(the CLI's default: both):

- ``PREFIX_residual(q, out)``: h(q) over the independent loop rows (R = n - m of them);
- ``PREFIX_constraint_jacobian(q, out)``: J = dh/dq over those rows (R x n, row-major);
- dynamics: ``PREFIX_gamma(q, qd, out)``: gamma = (d/dq (J qd)) qd over those rows;
- the tree's ``PREFIX_M(q)``, ``PREFIX_g(q)`` and ``PREFIX_tau(q, qd, qdd)`` (every coordinate free);
- ``PREFIX_closed_dynamics(q, qd_a, qdd_a, S, D, c, g, tau)``: at the assembled q (every coordinate),
  S = [I; -J_p^{-1} J_a] (n x m, actuated rows first as in robotspec.loops.dynamics), qd = S qd_a,
  s_p = -J_p^{-1} gamma(q, qd), D_a = S^T M S, c_a = S^T (tau_tree(q, qd, s) - g), g_a = S^T g and, when
  qdd_a is not NULL, tau_a = D_a qdd_a + c_a + g_a (= S^T tau_tree(q, qd, S qdd_a + s)). Any output pointer may
  be NULL;
- ``PREFIX_closed_inverse_dynamics(q, qd_a, qdd_a, tau)``: tau_a alone, without M or S: qd_p = -J_p^{-1} J_a qd_a,
  qdd_p = -J_p^{-1} (J_a qdd_a + gamma(q, qd)), tt = tau_tree(q, qd, qdd) and
  tau_a = tt_a - J_a^T J_p^{-T} tt_p (= S^T tt, S = [I; -J_p^{-1} J_a]), J_p factored once (P J_p = L U).

J_p is factored by Gaussian elimination with partial pivoting; both functions return 1 without writing when a
pivot falls below 1e-12 of J_p's largest entry (a direct singularity), else 0.

c_a holds every velocity-dependent force of the tree's tau (robotspec.codegen.generate: damping, friction,
springs too), as the NumPy module's c does through its bias b = C qd + g.

- fk: ``PREFIX_fk_newton`` and, where the chain has a closed form, ``PREFIX_fk`` (robotspec.codegen.closed_fk_c),
  with ``PREFIX_loop_sense`` when a loop joint's sense depends on the coordinates.
"""

from __future__ import annotations

import sympy

from robotspec.codegen.closed_fk_c import fk_c_text, needs_sense
from robotspec.codegen.generate import c_prefix, code_model, render
from robotspec.compile.straightline import ExpressionPrinter
from robotspec.dynamics.joint_frames import velocity_symbols
from robotspec.loops.check import LoopStructure
from robotspec.loops.constraints import velocity_product

SINGULAR_PIVOT = 1e-12

_SOLVERS = r'''
/* closed-chain kernels: J_p's LU and solves (robotspec.codegen.closed_c) */
static const int {P}_actuated[{m}] = {{{actuated}}};
static const int {P}_passive[{rp}] = {{{passive}}};

/* P J_p = L U in place (A: U on and above the diagonal, L's multipliers below, perm the row order, inv the
   reciprocals of U's diagonal) by Gaussian elimination with partial pivoting, rows whose entry is zero skipped;
   1 when a pivot is below {singular} of J_p's largest entry (a direct singularity), else 0 */
static int {P}_lu_passive(const double J[{rn}], double A[{rp}][{rp}], int perm[{rp}], double inv[{rp}])
{{
    double largest = 0.0;
    int i, j, k;
    for (i = 0; i < {rp}; ++i) {{
        perm[i] = i;
        for (j = 0; j < {rp}; ++j) {{
            A[i][j] = J[i * {n} + {P}_passive[j]];
            if (fabs(A[i][j]) > largest) largest = fabs(A[i][j]);
        }}
    }}
    for (k = 0; k < {rp}; ++k) {{
        int pivot = k;
        for (i = k + 1; i < {rp}; ++i) if (fabs(A[i][k]) > fabs(A[pivot][k])) pivot = i;
        if (!(fabs(A[pivot][k]) > {singular} * largest)) return 1;
        if (pivot != k) {{
            int t = perm[k]; perm[k] = perm[pivot]; perm[pivot] = t;
            for (j = 0; j < {rp}; ++j) {{ double x = A[k][j]; A[k][j] = A[pivot][j]; A[pivot][j] = x; }}
        }}
        inv[k] = 1.0 / A[k][k];
        for (i = k + 1; i < {rp}; ++i) {{
            double f;
            if (A[i][k] == 0.0) continue;
            f = A[i][k] *= inv[k];
            for (j = k + 1; j < {rp}; ++j) A[i][j] -= f * A[k][j];
        }}
    }}
    return 0;
}}

/* x = J_p^-1 b from {P}_lu_passive's factors (the factors' zero entries, a leg's rows outside its own columns,
   skipped) */
static void {P}_solve_passive(const double A[{rp}][{rp}], const int perm[{rp}], const double inv[{rp}],
                              const double b[{rp}], double x[{rp}])
{{
    int i, j;
    for (i = 0; i < {rp}; ++i) {{
        double v = b[perm[i]];
        for (j = 0; j < i; ++j) if (A[i][j] != 0.0) v -= A[i][j] * x[j];
        x[i] = v;
    }}
    for (i = {rp} - 1; i >= 0; --i) {{
        double v = x[i];
        for (j = i + 1; j < {rp}; ++j) if (A[i][j] != 0.0) v -= A[i][j] * x[j];
        x[i] = v * inv[i];
    }}
}}

'''

_DYNAMICS = r'''
int {P}_closed_dynamics(const double q[{n}], const double qd_a[{m}], const double qdd_a[{m}],
                        double S_out[{nm}], double D_out[{mm}], double c_out[{m}], double g_out[{m}],
                        double tau_out[{m}])
{{
    double J[{rn}], A[{rp}][{rp}], inv[{rp}], b[{rp}], x[{rp}], S[{n}][{m}], qd[{n}], s[{n}], gamma[{rp}];
    double Mt[{nn}], gt[{n}], tt[{n}], MS[{n}][{m}], Da[{m}][{m}], ca[{m}], ga[{m}];
    int perm[{rp}], i, j, k;
    {P}_constraint_jacobian(q, J);
    if ({P}_lu_passive(J, A, perm, inv)) return 1;
    for (i = 0; i < {n}; ++i) for (j = 0; j < {m}; ++j) S[i][j] = 0.0;
    for (j = 0; j < {m}; ++j) {{                   /* S = [I; -J_p^-1 J_a] column by column */
        S[{P}_actuated[j]][j] = 1.0;
        for (i = 0; i < {rp}; ++i) b[i] = -J[i * {n} + {P}_actuated[j]];
        {P}_solve_passive(A, perm, inv, b, x);
        for (i = 0; i < {rp}; ++i) S[{P}_passive[i]][j] = x[i];
    }}
    for (i = 0; i < {n}; ++i) {{
        qd[i] = 0.0;
        for (j = 0; j < {m}; ++j) qd[i] += S[i][j] * qd_a[j];
        s[i] = 0.0;
    }}
    {P}_gamma(q, qd, gamma);                      /* s_p = -J_p^-1 gamma(q, qd) */
    for (i = 0; i < {rp}; ++i) b[i] = -gamma[i];
    {P}_solve_passive(A, perm, inv, b, x);
    for (i = 0; i < {rp}; ++i) s[{P}_passive[i]] = x[i];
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


_FUSED = '''
/* y = J_p^-T c from {P}_lu_passive's factors: U^T v = c, L^T w = v, y[perm[i]] = w[i] */
static void {P}_solve_passive_transposed(const double A[{rp}][{rp}], const int perm[{rp}], const double inv[{rp}],
                                         const double c[{rp}], double y[{rp}])
{{
    double v[{rp}];
    int i, j;
    for (i = 0; i < {rp}; ++i) {{
        double x = c[i];
        for (j = 0; j < i; ++j) if (A[j][i] != 0.0) x -= A[j][i] * v[j];
        v[i] = x * inv[i];
    }}
    for (i = {rp} - 1; i >= 0; --i)
        for (j = i + 1; j < {rp}; ++j) if (A[j][i] != 0.0) v[i] -= A[j][i] * v[j];
    for (i = 0; i < {rp}; ++i) y[perm[i]] = v[i];
}}

/* tau_a = S^T tau_tree(q, qd, qdd) = tau_tree_a - J_a^T J_p^-T tau_tree_p with qd = S qd_a and qdd = S qdd_a + s,
   one straight-line function: the loop Jacobian, gamma and the tree's tau share their subexpressions (the sines
   and cosines once), each stage's lines written where its inputs are known; J_p factored once; no M, no S */
int {P}_closed_inverse_dynamics(const double q[{n}], const double qd_a[{m}], const double qdd_a[{m}],
                                double tau_out[{m}])
{{
    double J_[{rn}], A_[{rp}][{rp}], inv_[{rp}], b_[{rp}], x_[{rp}], gamma_[{rp}], qd[{n}], qdd[{n}], tt_[{n}];
    int perm_[{rp}], i_, j_;
{stage_q}
    if ({P}_lu_passive(J_, A_, perm_, inv_)) return 1;
    for (i_ = 0; i_ < {rp}; ++i_) {{
        b_[i_] = 0.0;
        for (j_ = 0; j_ < {m}; ++j_) b_[i_] -= J_[i_ * {n} + {P}_actuated[j_]] * qd_a[j_];
    }}
    {P}_solve_passive(A_, perm_, inv_, b_, x_);           /* qd_p = -J_p^-1 J_a qd_a */
    for (j_ = 0; j_ < {m}; ++j_) qd[{P}_actuated[j_]] = qd_a[j_];
    for (i_ = 0; i_ < {rp}; ++i_) qd[{P}_passive[i_]] = x_[i_];
{stage_qd}
    for (i_ = 0; i_ < {rp}; ++i_) {{
        b_[i_] = -gamma_[i_];
        for (j_ = 0; j_ < {m}; ++j_) b_[i_] -= J_[i_ * {n} + {P}_actuated[j_]] * qdd_a[j_];
    }}
    {P}_solve_passive(A_, perm_, inv_, b_, x_);           /* qdd_p = -J_p^-1 (J_a qdd_a + gamma) */
    for (j_ = 0; j_ < {m}; ++j_) qdd[{P}_actuated[j_]] = qdd_a[j_];
    for (i_ = 0; i_ < {rp}; ++i_) qdd[{P}_passive[i_]] = x_[i_];
{stage_qdd}
    for (i_ = 0; i_ < {rp}; ++i_) b_[i_] = tt_[{P}_passive[i_]];
    {P}_solve_passive_transposed(A_, perm_, inv_, b_, x_);   /* J_p^-T tau_tree_p */
    for (j_ = 0; j_ < {m}; ++j_) {{
        double v = tt_[{P}_actuated[j_]];
        for (i_ = 0; i_ < {rp}; ++i_) v -= J_[i_ * {n} + {P}_actuated[j_]] * x_[i_];
        tau_out[j_] = v;
    }}
    return 0;
}}
'''


def _fused_stages(model) -> dict:
    """{"stage_q", "stage_qd", "stage_qdd"}: the C lines of the shared program that the loop Jacobian (into J_),
    gamma (gamma_) and the tree's tau (tt_) need, split by the last input each line reads (q, then qd, then
    qdd), each output written in the first stage that has its inputs."""
    program = model.program
    outputs = {"constraint_jacobian": "J_", "gamma": "gamma_", "tau": "tt_"}
    live = program.live(list(outputs))
    taken = {symbol.name for symbol, _ in program.assignments}
    if taken & {"J_", "A_", "inv_", "b_", "x_", "gamma_", "qd", "qdd", "tt_", "perm_", "i_", "j_", "v"}:
        raise ValueError("a generated intermediate's name clashes with closed_inverse_dynamics' locals")
    names = {symbol: f"{arg}[{i}]" for arg in ("q", "qd", "qdd") for i, symbol in enumerate(model.inputs[arg])}
    names.update({symbol: symbol.name for symbol, _ in program.assignments})
    printer = ExpressionPrinter("c", names)
    rates = {"qd": set(model.inputs["qd"]), "qdd": set(model.inputs["qdd"])}
    level: dict = {}

    def stage_of(expr) -> int:
        symbols = expr.free_symbols
        own = 2 if symbols & rates["qdd"] else 1 if symbols & rates["qd"] else 0
        return max([own] + [level[s] for s in symbols if s in level])
    stages: list[list[str]] = [[], [], []]
    for symbol, expr in live:
        level[symbol] = stage_of(expr)
        stages[level[symbol]].append(f"    const double {symbol.name} = {printer(expr)};")
    for name, target in outputs.items():
        matrix = program.outputs[name]
        latest = {"constraint_jacobian": 0, "gamma": 1, "tau": 2}[name]
        for k, entry in enumerate(matrix):
            if stage_of(entry) > latest:
                raise ValueError(f"{name} reads an input it cannot have at its stage")
            stages[latest].append(f"    {target}[{k}] = {printer(entry)};")
    return {"stage_q": "\n".join(stages[0]), "stage_qd": "\n".join(stages[1]), "stage_qdd": "\n".join(stages[2])}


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

/*
 * The closed chain's inverse dynamics alone, tau_a = S^T tau_tree(q, S qd_a, S qdd_a + s), at the assembled q:
 * J_p factored once, no mass matrix. Returns 1 (nothing written) at a direct singularity, else 0.
 */
int {P}_closed_inverse_dynamics(const double q[{n}], const double qd_a[{m}], const double qdd_a[{m}],
                                double tau_out[{m}]);
'''


WHAT = ("dynamics", "fk")


def closed_c_files(structure: LoopStructure, header_name: str | None = None, prefix: str | None = None,
                   what: tuple[str, ...] = ("dynamics",)) -> dict:
    """{"header", "source"} (or {"source"} alone without ``header_name``) of the module docstring's functions:
    ``what`` 'dynamics' (gamma, the tree's M, g, tau and the projected dynamics) and 'fk'
    (robotspec.codegen.closed_fk_c), the loop residual and Jacobian always."""
    spec = structure.spec
    equations = structure.kernel.equations
    rows = list(structure.rows)
    matrices = {"residual": sympy.ImmutableMatrix([equations.h[r] for r in rows]),
                "constraint_jacobian": sympy.ImmutableMatrix([list(equations.J.row(r)) for r in rows])}
    if "dynamics" in what:
        gamma, rates = velocity_product(equations)
        rename = dict(zip(rates, velocity_symbols(spec)))
        matrices["gamma"] = sympy.ImmutableMatrix([gamma[r] for r in rows]).xreplace(rename)
    if "fk" in what and needs_sense(structure):
        matrices["loop_sense"] = sympy.ImmutableMatrix(equations.sense)
    overrides = {p.name: structure.values[p.symbol] for p in spec.parameters}
    model = code_model(spec, ("M", "g", "tau") if "dynamics" in what else (), "baked", overrides, matrices=matrices)
    files = render(model, "c", header_name, prefix)
    P = c_prefix(model, prefix)
    n, m = spec.n, len(equations.actuated)
    names = {"P": P, "n": n, "m": m, "rp": len(rows), "nm": n * m, "mm": m * m, "rn": len(rows) * n,
             "nn": n * n, "singular": repr(SINGULAR_PIVOT),
             "actuated": ", ".join(map(str, equations.actuated)), "passive": ", ".join(map(str, equations.passive))}
    body = _SOLVERS.format(**names)
    prototype = ""
    if "dynamics" in what:
        prototype += _PROTOTYPE.format(**{**names,
                                          "actuated": ", ".join(spec.coordinates[i].name for i in equations.actuated),
                                          "passive": ", ".join(spec.coordinates[i].name for i in equations.passive)})
        body += _DYNAMICS.format(**names) + _FUSED.format(**names, **_fused_stages(model))
    if "fk" in what:
        source, prototypes = fk_c_text(structure, P, names)
        body += source
        prototype += "\n/* fk of the closed chain (robotspec.codegen.closed_fk_c) */\n" + prototypes + "\n"
    if "header" in files:
        guard_end = files["header"].rindex("#endif")
        files["header"] = files["header"][:guard_end] + prototype.lstrip("\n") + "\n" + files["header"][guard_end:]
        files["source"] += body
    else:
        source = files["source"]
        guard_end = source.index("#endif")
        files["source"] = source[:guard_end] + prototype.lstrip("\n") + "\n" + source[guard_end:] + body
    return files
