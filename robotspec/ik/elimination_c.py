"""The elimination (robotspec.ik.elimination) of one arm as standalone C: ``PREFIX_ik(T, q, valid)``.

The generated function follows :class:`robotspec.ik.elimination.Elimination` for the arm's
first working ordering (the cheapest: a revolute eliminated-variable joint q_3, the fewest
eigenvalues left after the spurious roots, a constant deflation, the pose's frame on the
left side), with the same constants baked in (the ordering's frames, the seeded shift and
Moebius map, robotspec.ik.eliminant's expansion of both sides):

1. the pose's frame P (two 4 x 4 products), K(P) (the fourteen quantities' transfer matrix),
   the side holding P as Pre[alpha] K(P) Post[beta] and the other side's constant
   coefficients: no per-pose interpolation;
2. the left null space of B's eight non-constant columns (constant where B is; else the
   Householder QR of the 14 x 8 matrix, the last six columns of Q), the 12 x 12 matrix
   quadratic N(y);
3. the spurious roots deflated: x_3 = +/- i (the tangent half-angle's poles, at y = (d i - b) /
   (a - c i)) make N(y) singular of rank 6 (the seed's arm, the Panda) or 8 (a calibrated UR5).
   Where their null vectors are the same at every pose (Elimination.deflation), one constant
   orthonormal Q = [Q1 Q2] completes them, and Q2^T C Q2 of the companion matrix C (12 x 12 or
   16 x 16) is formed directly as Q2a^T Q2b + Q2b^T X Q2, X Q2 = -N2^-1 (N0 Q2a + N1 Q2b). Elsewhere
   per pose: N(y*)'s null vectors v by complex Gaussian elimination with complete pivoting give
   the companion's eigenvectors [v; y v], whose real and imaginary parts span a real invariant
   subspace, and Q from their Householder QR (nothing deflates where a null vector's residual
   is above 1e-10 or the parts are dependent). Either way a similarity: no root is lost;
4. its eigenvalues by a written-out real QR algorithm (balancing, reduction to Hessenberg form
   by stabilised elementary transformations, then Francis double-shift QR: EISPACK's balanc,
   elmhes and hqr, Numerical Recipes sec. 11.5-11.6), no LAPACK, so that the file compiles and links alone
   (``cc -O2 file.c -lm``, C99 with <complex.h> for step 3): LAPACK's dgeev is not on every system robotspec runs on and would need
   a link flag and a Fortran ABI. -O3 runs it about a fifth faster than -O2 (bench/README.md);
   no -march flag is needed (-march=native gained nothing measurable) or written into the file;
5. for each real eigenvalue y the null vector of N(y) by two steps of inverse iteration (LU
   with partial pivoting), then q_3, q_4, q_5, q_1, q_2 (least squares: B's pseudo-inverse,
   constant or from the QR of step 2) and q_6, as in the NumPy code;
6. every root polished by up to NEWTON_STEPS Gauss-Newton steps on the chain's pose (the geometric
   Jacobian from the axis lines: [u x (p - a); u] for a revolute joint, [u; 0] for a prismatic
   one), none once the error is below 1e-14, and kept when it reproduces the pose to 1e-10 (position m, rotation angle rad),
   duplicates (1e-7) once; angles wrapped into (-pi, pi].

Where two real eigenvalues (nearly) coincide (a repeated eliminated-joint value), further
orderings (up to ALTERNATIVES, as the NumPy path) are solved and their roots added.
``valid[k]`` marks the roots kept; the return value is their count.
"""

from __future__ import annotations

import numpy as np

NEWTON_STEPS = 4


def _array(name: str, values) -> str:
    flat = np.asarray(values, dtype=float).ravel()
    body = ",".join(repr(float(x)) for x in flat)
    return f"static const double {name}[{len(flat)}] = {{{body}}};"


def _side(name: str, index: int, pre, post, constant, monomials: list[int]) -> tuple[list[str], str]:
    """One side's arrays (robotspec.ik.eliminant.Eliminant: Pre without its constant row, Post, or the constant
    coefficients) and its initialiser fields: n_alpha, n_beta, pre, post, constant, the monomial of each (alpha,
    beta)."""
    if constant is not None:
        return [_array(f"{name}_CONST_{index}", constant[0])], f"0, 0, 0, 0, {name}_CONST_{index}, 0"
    arrays = [_array(f"{name}_PRE_{index}", pre[:, 1:, :]), _array(f"{name}_POST_{index}", post),
              f"static const int {name}_INDEX_{index}[{len(monomials)}] = {{{','.join(map(str, monomials))}}};"]
    return arrays, (f"{len(pre)}, {post.shape[1]}, {name}_PRE_{index}, {name}_POST_{index}, 0, "
                    f"{name}_INDEX_{index}")


def _ordering(elimination, ordering, index: int) -> tuple[list[str], str]:
    """One ordering's constant arrays and its initialiser (module docstring)."""
    types = ordering.types(elimination.chain)
    sides = elimination.eliminant(ordering)
    frames = elimination._frames(ordering, np.eye(4)[None])[0]
    f = elimination.chain.frames
    # the pose's frame P = A X B: X = T^-1, P = F_7 T^-1 F_1 (G_6 G_0); reversed X = T, P = F_1^-1 T F_7^-1
    a, b = (np.linalg.inv(f[0]), np.linalg.inv(f[6])) if ordering.reverse else (f[6], f[0])
    arrays = [_array(f"FRAMES_{index}", frames), _array(f"POSE_A_{index}", a), _array(f"POSE_B_{index}", b)]
    more, left = _side("LEFT", index, sides.left_pre, sides.left_post, sides.left_constant, list(range(27)))
    arrays += more
    right_order = [3 * (c % 3) + c // 3 for c in range(9)]     # the product's (k_2, k_1) to b's 3 k_1 + k_2
    more, right = _side("RIGHT", index, sides.right_pre, sides.right_post,
                        None if sides.right_constant is None else sides.right(np.eye(4)[None]), right_order)
    arrays += more
    if sides.null is not None:
        arrays += [_array(f"NULL_{index}", sides.null), _array(f"SOLVE_{index}", sides.solve)]
        null = f"NULL_{index}, SOLVE_{index}"
    else:
        null = "0, 0"
    basis = elimination.deflation(ordering)
    if basis is not None:
        arrays += [_array(f"DEFLATION_{index}", basis), _array(f"DEFLATION_TOP_{index}", basis[:12].T @ basis[12:])]
        deflation = f"{basis.shape[1]}, DEFLATION_{index}, DEFLATION_TOP_{index}"
    else:
        deflation = "0, 0, 0"
    offset = 0.0 if types[2] else float(elimination.shift)
    init = (f"{{{{{','.join(str(int(x)) for x in types)}}}, {{{','.join(str(j) for j in ordering.joints)}}}, "
            f"{ordering.pose_index}, {int(ordering.reverse)}, {ordering.sign!r}, {offset!r}, FRAMES_{index}, "
            f"POSE_A_{index}, POSE_B_{index}, {{{left}}}, {{{right}}}, {null}, {deflation}}}")
    return arrays, init


def c_source(elimination, prefix: str) -> str:
    """The C source of ``prefix``_ik for ``elimination`` (module docstring): its first working ordering (the
    cheapest, robotspec.ik.elimination.Elimination._cost) and up to ALTERNATIVES more for poses with a repeated
    root, as robotspec.ik.elimination does."""
    from robotspec.ik.elimination import ALTERNATIVES
    arrays, inits = [], []
    for index, ordering in enumerate(elimination.orderings[:1 + ALTERNATIVES]):
        more, init = _ordering(elimination, ordering, index)
        arrays += more
        inits.append(init)
    constants = [
        _array("FRAMES", np.array(elimination.chain.frames)),
        f"static const int CHAIN_PRISMATIC[6] = {{{','.join(str(int(x)) for x in elimination.chain.prismatic)}}};",
        _array("MOEBIUS", elimination.moebius),
        *arrays,
        ORDERING_TYPE,
        f"#define ORDERING_COUNT {len(inits)}",
        f"static const ordering_t ORDERINGS[ORDERING_COUNT] = {{{', '.join(inits)}}};",
    ]
    return (HEADER.replace("PREFIX", prefix) + "\n".join(constants) + "\n"
            + BODY.replace("PREFIX", prefix).replace("NEWTON_STEPS", str(NEWTON_STEPS)))


def c_files(elimination, prefix: str, header_name: str | None = None) -> dict[str, str]:
    """{"source": ...} of :func:`c_source`, and with ``header_name`` {"header": its prototype, "source": ...}."""
    source = c_source(elimination, prefix)
    if header_name is None:
        return {"source": source}
    guard = f"{prefix.upper()}_IK_H"
    header = (f"#ifndef {guard}\n#define {guard}\n\n#define {prefix.upper()}_IK_SOLUTIONS 24\n"
              f"#define {prefix.upper()}_IK_COORDINATES 6\n\nint {prefix}_ik(const double T[16], double q[24 * 6], "
              f"int valid[24]);\n\n#endif /* {guard} */\n")
    return {"header": header, "source": source.replace("#include <string.h>\n",
                                                      f'#include <string.h>\n#include "{header_name}"\n', 1)}


ORDERING_TYPE = """typedef struct {                /* a side: Pre[alpha] K(P) Post[beta], or constant */
    int alpha, beta;
    const double *pre, *post, *constant;  /* (alpha, 14, 15), (15, beta); or (monomials, 14) */
    const int *monomial;                  /* the coefficient's row of each (alpha, beta) */
} side_t;
typedef struct {
    int types[6], joints[6], pose_index, reverse;
    double sign, offset3;
    const double *frames, *pose_a, *pose_b; /* F'_1 .. F'_7 (the pose's unused); P = A T^-1 B (A T B reversed) */
    side_t left, right;
    const double *null, *solve;           /* (6, 14), (8, 14) where the right side is constant */
    int deflated;                         /* m where the spurious roots deflate by one Q2 at every pose, else 0 */
    const double *deflation, *deflation_top; /* that Q2 (24, m), and Q2a^T Q2b (m, m) of its halves */
} ordering_t;"""


HEADER = """/* PREFIX_ik: every solution of a 6-joint arm by elimination (Raghavan and Roth 1993, Manocha and
 * Canny 1994), generated by robotspec codegen --what ik (robotspec/ik/elimination_c.py).
 * int PREFIX_ik(const double T[16], double q[24 * 6], int valid[24]): T the world pose (row-major 4 x 4,
 * tool included); q the roots in joint order, valid[k] 1 where root k reproduces T to 1e-10; returns
 * the count. Standalone: cc -O2 file.c -lm (-O3 runs it about a fifth faster). */
#include <complex.h>
#include <math.h>
#include <string.h>

"""

BODY = r"""
#define N12 12
#define PI_ 3.141592653589793
#define N24 24
#define NEAR_REAL 1e-3   /* candidates: a close real pair may come out of hqr as complex; fk decides */

static void mul4(const double *a, const double *b, double *c) {
    double t[16];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            t[4 * i + j] = a[4 * i] * b[j] + a[4 * i + 1] * b[4 + j] + a[4 * i + 2] * b[8 + j] + a[4 * i + 3] * b[12 + j];
    memcpy(c, t, sizeof t);
}

static void inv4(const double *h, double *out) {
    double t[16];
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) t[4 * i + j] = h[4 * j + i];
        t[4 * i + 3] = -(h[i] * h[3] + h[4 + i] * h[7] + h[8 + i] * h[11]);
    }
    t[12] = t[13] = t[14] = 0.0; t[15] = 1.0;
    memcpy(out, t, sizeof t);
}

static void motion(double q, int prismatic, double *m) {
    memset(m, 0, 16 * sizeof(double));
    m[0] = m[5] = m[10] = m[15] = 1.0;
    if (prismatic) { m[11] = q; return; }
    double c = cos(q), s = sin(q);
    m[0] = c; m[1] = -s; m[4] = s; m[5] = c;
}

static void trig(double q, int prismatic, double *t) {
    t[0] = 1.0;
    if (prismatic) { t[1] = q; t[2] = q * q; } else { t[1] = cos(q); t[2] = sin(q); }
}

/* F'_1 .. F'_7 of the ordering at the pose T: the constant ones, and P = A T^-1 B (A T B where reversed). */
static void frames_of(const ordering_t *o, const double *T, double out[7][16]) {
    double x[16];
    memcpy(out, o->frames, 7 * 16 * sizeof(double));
    if (o->reverse) memcpy(x, T, sizeof x); else inv4(T, x);
    mul4(o->pose_a, x, x);
    mul4(x, o->pose_b, out[o->pose_index]);
}

/* K(h) (15 x 15, row-major): the fifteen quantities (1, l, p, p.p, p.l, p x l, (p.p) l - 2 (p.l) p) of
 * (R l, R p + t) as K(h) times those of (l, p) (robotspec/ik/eliminant.py). */
static void transfer(const double *h, double *k) {
    double r[3][3], t[3] = {h[3], h[7], h[11]}, u[3], cr[3][3];
    for (int i = 0; i < 3; i++) for (int j = 0; j < 3; j++) r[i][j] = h[4 * i + j];
    double tau = t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
    for (int j = 0; j < 3; j++) u[j] = r[0][j] * t[0] + r[1][j] * t[1] + r[2][j] * t[2];
    for (int j = 0; j < 3; j++) {                        /* [t]x R */
        cr[0][j] = t[1] * r[2][j] - t[2] * r[1][j];
        cr[1][j] = t[2] * r[0][j] - t[0] * r[2][j];
        cr[2][j] = t[0] * r[1][j] - t[1] * r[0][j];
    }
    memset(k, 0, 225 * sizeof(double));
#define K(i, j) k[15 * (i) + (j)]
    K(0, 0) = K(7, 7) = K(8, 8) = 1.0;
    K(7, 0) = tau;
    for (int i = 0; i < 3; i++) {
        K(4 + i, 0) = t[i];
        K(7, 4 + i) = 2.0 * u[i];
        K(8, 1 + i) = u[i];
        K(12 + i, 8) = -2.0 * t[i];
        for (int j = 0; j < 3; j++) {
            K(1 + i, 1 + j) = K(4 + i, 4 + j) = K(9 + i, 9 + j) = K(12 + i, 12 + j) = r[i][j];
            K(9 + i, 1 + j) = cr[i][j];
            K(12 + i, 1 + j) = tau * r[i][j] - 2.0 * t[i] * u[j];
            K(12 + i, 9 + j) = -2.0 * cr[i][j];
        }
    }
#undef K
}

/* One side's coefficients (monomials x 14, row-major) at the pose's frame p: Pre[alpha] K(p) Post[beta]
 * (K(p^-1) on the right side), or the constant ones. */
static void side(const side_t *s, const double *p, int inverse, double *out, int monomials) {
    if (s->constant) { memcpy(out, s->constant, monomials * 14 * sizeof(double)); return; }
    double k[225], w[15 * 27], h[16];
    if (inverse) { inv4(p, h); transfer(h, k); } else transfer(p, k);
    int nb = s->beta;
    for (int i = 0; i < 15; i++)
        for (int j = 0; j < nb; j++) {
            double sum = 0.0;
            for (int l = 0; l < 15; l++) sum += k[15 * i + l] * s->post[nb * l + j];
            w[nb * i + j] = sum;
        }
    for (int a = 0; a < s->alpha; a++)
        for (int b = 0; b < nb; b++) {
            double *row = out + 14 * s->monomial[nb * a + b];
            const double *pre = s->pre + 14 * 15 * a;
            for (int r = 0; r < 14; r++) {
                double sum = 0.0;
                for (int l = 0; l < 15; l++) sum += pre[15 * r + l] * w[nb * l + b];
                row[r] = sum;
            }
        }
}

/* Householder QR of X (14 x 8, column-major x[14 * j + i]): Q (14 x 14, column-major), R in x. */
static void householder(double *x, double *qm) {
    memset(qm, 0, 14 * 14 * sizeof(double));
    for (int i = 0; i < 14; i++) qm[15 * i] = 1.0;
    for (int k = 0; k < 8; k++) {
        double norm = 0.0, v[14];
        for (int i = k; i < 14; i++) norm += x[14 * k + i] * x[14 * k + i];
        norm = sqrt(norm);
        if (norm == 0.0) continue;
        double alpha = x[14 * k + k] > 0 ? -norm : norm;
        for (int i = 0; i < 14; i++) v[i] = i < k ? 0.0 : x[14 * k + i];
        v[k] -= alpha;
        double vv = 0.0;
        for (int i = k; i < 14; i++) vv += v[i] * v[i];
        if (vv == 0.0) continue;
        for (int j = k; j < 8; j++) {
            double s = 0.0;
            for (int i = k; i < 14; i++) s += v[i] * x[14 * j + i];
            s *= 2.0 / vv;
            for (int i = k; i < 14; i++) x[14 * j + i] -= s * v[i];
        }
        for (int j = 0; j < 14; j++) {          /* Q <- Q H (row j of Q times H) */
            double s = 0.0;
            for (int i = k; i < 14; i++) s += qm[14 * i + j] * v[i];
            s *= 2.0 / vv;
            for (int i = k; i < 14; i++) qm[14 * i + j] -= s * v[i];
        }
    }
}

static int lu(double *a, int n, int *pivot, double floor) {
    /* in place, row-major, partial pivoting; a pivot below ``floor`` is set to it (inverse iteration on a
     * singular matrix) and 0 returned, else 1 */
    int regular = 1;
    for (int k = 0; k < n; k++) {
        int p = k;
        for (int i = k + 1; i < n; i++) if (fabs(a[n * i + k]) > fabs(a[n * p + k])) p = i;
        pivot[k] = p;
        if (p != k) for (int j = 0; j < n; j++) { double t = a[n * k + j]; a[n * k + j] = a[n * p + j]; a[n * p + j] = t; }
        if (fabs(a[n * k + k]) <= floor) { a[n * k + k] = a[n * k + k] < 0 ? -floor : floor; regular = 0; }
        if (a[n * k + k] == 0.0) return 0;
        for (int i = k + 1; i < n; i++) {
            double f = a[n * i + k] /= a[n * k + k];
            for (int j = k + 1; j < n; j++) a[n * i + j] -= f * a[n * k + j];
        }
    }
    return regular;
}

static void lu_solve(const double *a, int n, const int *pivot, double *b) {
    for (int k = 0; k < n; k++) { int p = pivot[k]; if (p != k) { double t = b[k]; b[k] = b[p]; b[p] = t; } }
    for (int i = 0; i < n; i++) for (int j = 0; j < i; j++) b[i] -= a[n * i + j] * b[j];
    for (int i = n - 1; i >= 0; i--) { for (int j = i + 1; j < n; j++) b[i] -= a[n * i + j] * b[j]; b[i] /= a[n * i + i]; }
}

/* lu_solve for the ``width`` columns of b (row-major n x width) at once (inner loops along a row). */
static void lu_solve_rows(const double *a, int n, const int *pivot, double *b, int width) {
    for (int k = 0; k < n; k++) {
        int p = pivot[k];
        if (p != k) for (int j = 0; j < width; j++) { double t = b[width * k + j]; b[width * k + j] = b[width * p + j]; b[width * p + j] = t; }
    }
    for (int i = 0; i < n; i++)
        for (int l = 0; l < i; l++) { double f = a[n * i + l]; for (int j = 0; j < width; j++) b[width * i + j] -= f * b[width * l + j]; }
    for (int i = n - 1; i >= 0; i--) {
        for (int l = i + 1; l < n; l++) { double f = a[n * i + l]; for (int j = 0; j < width; j++) b[width * i + j] -= f * b[width * l + j]; }
        double inverse = 1.0 / a[n * i + i];
        for (int j = 0; j < width; j++) b[width * i + j] *= inverse;
    }
}

/* Eigenvalues of a real n x n matrix (row-major, destroyed): elmhes then hqr (Numerical Recipes 11.5-11.6). */
static int eigenvalues(double *a, int n, double *wr, double *wi) {
#define A(i, j) a[n * (i) + (j)]
    for (int done = 0; !done;) {                          /* balancing (balanc): eigenvalues unchanged */
        done = 1;
        for (int i = 0; i < n; i++) {
            double r = 0.0, c = 0.0;
            for (int j = 0; j < n; j++) if (j != i) { c += fabs(A(j, i)); r += fabs(A(i, j)); }
            if (c == 0.0 || r == 0.0) continue;
            double g = r / 2.0, f = 1.0, s = c + r;
            while (c < g) { f *= 2.0; c *= 4.0; }
            g = r * 2.0;
            while (c > g) { f /= 2.0; c /= 4.0; }
            if ((c + r) / f < 0.95 * s) {
                done = 0;
                for (int j = 0; j < n; j++) A(i, j) /= f;
                for (int j = 0; j < n; j++) A(j, i) *= f;
            }
        }
    }
    for (int m = 1; m < n - 1; m++) {
        double x = 0.0; int i = m;
        for (int j = m; j < n; j++) if (fabs(A(j, m - 1)) > fabs(x)) { x = A(j, m - 1); i = j; }
        if (i != m) {
            for (int j = m - 1; j < n; j++) { double t = A(i, j); A(i, j) = A(m, j); A(m, j) = t; }
            for (int j = 0; j < n; j++) { double t = A(j, i); A(j, i) = A(j, m); A(j, m) = t; }
        }
        if (x != 0.0)
            for (i = m + 1; i < n; i++) {
                double y = A(i, m - 1);
                if (y != 0.0) {
                    y /= x; A(i, m - 1) = y;
                    for (int j = m; j < n; j++) A(i, j) -= y * A(m, j);
                    for (int j = 0; j < n; j++) A(j, m) += y * A(j, i);
                }
            }
    }
    for (int i = 2; i < n; i++) for (int j = 0; j < i - 1; j++) A(i, j) = 0.0;
    double anorm = 0.0, p = 0, q = 0, r = 0, s, t = 0.0, w, x, y, z;
    for (int i = 0; i < n; i++) for (int j = (i > 0 ? i - 1 : 0); j < n; j++) anorm += fabs(A(i, j));
    int nn = n - 1;
    while (nn >= 0) {
        int its = 0, l;
        do {
            for (l = nn; l >= 1; l--) {
                s = fabs(A(l - 1, l - 1)) + fabs(A(l, l));
                if (s == 0.0) s = anorm;
                if (fabs(A(l, l - 1)) + s == s) { A(l, l - 1) = 0.0; break; }
            }
            x = A(nn, nn);
            if (l == nn) { wr[nn] = x + t; wi[nn--] = 0.0; }
            else {
                y = A(nn - 1, nn - 1); w = A(nn, nn - 1) * A(nn - 1, nn);
                if (l == nn - 1) {
                    p = 0.5 * (y - x); q = p * p + w; z = sqrt(fabs(q)); x += t;
                    if (q >= 0.0) {
                        z = p + (p >= 0 ? fabs(z) : -fabs(z));
                        wr[nn - 1] = wr[nn] = x + z;
                        if (z != 0.0) wr[nn] = x - w / z;
                        wi[nn - 1] = wi[nn] = 0.0;
                    } else {
                        wr[nn - 1] = wr[nn] = x + p;
                        wi[nn - 1] = -(wi[nn] = z);
                    }
                    nn -= 2;
                } else {
                    if (its == 300) return 0;
                    if (its == 10 || its == 20) {
                        t += x;
                        for (int i = 0; i <= nn; i++) A(i, i) -= x;
                        s = fabs(A(nn, nn - 1)) + fabs(A(nn - 1, nn - 2));
                        y = x = 0.75 * s; w = -0.4375 * s * s;
                    }
                    ++its;
                    int m;
                    for (m = nn - 2; m >= l; m--) {
                        z = A(m, m); r = x - z; s = y - z;
                        p = (r * s - w) / A(m + 1, m) + A(m, m + 1);
                        q = A(m + 1, m + 1) - z - r - s; r = A(m + 2, m + 1);
                        s = fabs(p) + fabs(q) + fabs(r);
                        p /= s; q /= s; r /= s;
                        if (m == l) break;
                        double u = fabs(A(m, m - 1)) * (fabs(q) + fabs(r));
                        double v = fabs(p) * (fabs(A(m - 1, m - 1)) + fabs(z) + fabs(A(m + 1, m + 1)));
                        if (u + v == v) break;
                    }
                    for (int i = m + 2; i <= nn; i++) { A(i, i - 2) = 0.0; if (i != m + 2) A(i, i - 3) = 0.0; }
                    for (int k = m; k <= nn - 1; k++) {
                        if (k != m) {
                            p = A(k, k - 1); q = A(k + 1, k - 1); r = 0.0;
                            if (k != nn - 1) r = A(k + 2, k - 1);
                            if ((x = fabs(p) + fabs(q) + fabs(r)) != 0.0) { p /= x; q /= x; r /= x; }
                        }
                        double sq = sqrt(p * p + q * q + r * r);
                        if ((s = (p >= 0 ? sq : -sq)) != 0.0) {
                            if (k == m) { if (l != m) A(k, k - 1) = -A(k, k - 1); }
                            else A(k, k - 1) = -s * x;
                            p += s; x = p / s; y = q / s; z = r / s; q /= p; r /= p;
                            for (int j = k; j <= nn; j++) {
                                p = A(k, j) + q * A(k + 1, j);
                                if (k != nn - 1) { p += r * A(k + 2, j); A(k + 2, j) -= p * z; }
                                A(k + 1, j) -= p * y; A(k, j) -= p * x;
                            }
                            int mmin = nn < k + 3 ? nn : k + 3;
                            for (int i = l; i <= mmin; i++) {
                                p = x * A(i, k) + y * A(i, k + 1);
                                if (k != nn - 1) { p += z * A(i, k + 2); A(i, k + 2) -= p * r; }
                                A(i, k + 1) -= p * q; A(i, k) -= p;
                            }
                        }
                    }
                }
            }
        } while (l < nn - 1);
    }
    return 1;
#undef A
}

/* Q2^T C Q2 (m x m, row-major) of the companion matrix C = [0 I; X0 X1] (24 x 24) and Q2 (24 x m, row-major). */
static void project(const double *c, const double *q2, int m, double *out) {
    double cq[N24 * N24];
    memcpy(cq, q2 + m * N12, N12 * m * sizeof(double));  /* C Q2: C's first twelve rows are [0 I] */
    memset(cq + m * N12, 0, N12 * m * sizeof(double));
    for (int i = N12; i < N24; i++)
        for (int l = 0; l < N24; l++) { double f = c[N24 * i + l]; for (int j = 0; j < m; j++) cq[m * i + j] += f * q2[m * l + j]; }
    memset(out, 0, m * m * sizeof(double));               /* Q2^T (C Q2) */
    for (int l = 0; l < N24; l++)
        for (int i = 0; i < m; i++) { double f = q2[m * l + i]; for (int j = 0; j < m; j++) out[m * i + j] += f * cq[m * l + j]; }
}

/* The spurious roots x3 = +/- i deflated (module docstring, step 3): the null vectors v of N(y) at
 * y = (d i - b) / (a - c i) (Gaussian elimination with complete pivoting, complex; rank where a pivot falls
 * below 1e-8 of the first; each v kept only if |N(y) v| <= 1e-10 |N(y)| |v|), the companion's eigenvectors
 * [v; y v] there, their real and imaginary parts W spanning an invariant subspace of the real companion
 * matrix C; with Q = [Q1 Q2] = H_1 .. H_r (Householder QR of W), Q2^T C Q2 (``out``, row-major, the returned
 * size) has C's other eigenvalues (C = [0 I; X0 X1], the companion matrix). C itself (24) where nothing
 * deflates. */
static int deflate(const double *c, const double n[3][N12 * N12], double ma, double mb, double mc, double md,
                   double *out) {
    double complex y = (md * I - mb) / (ma - mc * I), p[N12 * N12], n_y[N12 * N12];
    int column[N12], rank = 0;
    double scale = 0.0;
    for (int i = 0; i < N12 * N12; i++) {
        n_y[i] = p[i] = n[0][i] + y * n[1][i] + y * y * n[2][i];
        scale += creal(p[i]) * creal(p[i]) + cimag(p[i]) * cimag(p[i]);
    }
    for (int j = 0; j < N12; j++) column[j] = j;
    double first = 0.0;
    for (int k = 0; k < N12; k++) {
        int pi = k, pj = k;
        double big = -1.0;
        for (int i = k; i < N12; i++) for (int j = k; j < N12; j++) {
            double size = creal(p[N12 * i + j]) * creal(p[N12 * i + j]) + cimag(p[N12 * i + j]) * cimag(p[N12 * i + j]);
            if (size > big) { big = size; pi = i; pj = j; }
        }
        if (k == 0) first = big;
        if (!(big > 1e-16 * first)) break;                 /* |pivot| below 1e-8 of the first */
        for (int j = 0; j < N12; j++) { double complex t = p[N12 * k + j]; p[N12 * k + j] = p[N12 * pi + j]; p[N12 * pi + j] = t; }
        for (int i = 0; i < N12; i++) { double complex t = p[N12 * i + k]; p[N12 * i + k] = p[N12 * i + pj]; p[N12 * i + pj] = t; }
        int t = column[k]; column[k] = column[pj]; column[pj] = t;
        double complex inverse = conj(p[N12 * k + k]) / big;
        for (int i = k + 1; i < N12; i++) {
            double complex f = p[N12 * i + k] * inverse;
            for (int j = k + 1; j < N12; j++) p[N12 * i + j] -= f * p[N12 * k + j];
        }
        rank = k + 1;
    }
    double w[N24 * N24], hv[N24][N24], hh[N24];           /* W column-major; the reflectors */
    int r = 0;
    for (int f = 0; rank > 0 && f < N12 - rank; f++) {
        double complex x[N12], v[N12];
        for (int l = 0; l < N12; l++) x[l] = l == rank + f ? 1.0 : 0.0;
        for (int i = rank - 1; i >= 0; i--) {
            double complex s = p[N12 * i + rank + f];
            for (int l = i + 1; l < rank; l++) s += p[N12 * i + l] * x[l];
            double complex pivot = p[N12 * i + i];
            x[i] = -s * conj(pivot) / (creal(pivot) * creal(pivot) + cimag(pivot) * cimag(pivot));
        }
        double vv = 0.0, residual = 0.0;
        for (int l = 0; l < N12; l++) { v[column[l]] = x[l]; vv += creal(x[l]) * creal(x[l]) + cimag(x[l]) * cimag(x[l]); }
        for (int i = 0; i < N12; i++) {
            double complex s = 0.0;
            for (int l = 0; l < N12; l++) s += n_y[N12 * i + l] * v[l];
            residual += creal(s) * creal(s) + cimag(s) * cimag(s);
        }
        if (!(residual <= 1e-20 * scale * vv)) continue;
        for (int l = 0; l < N12; l++) {
            w[N24 * r + l] = creal(v[l]); w[N24 * (r + 1) + l] = cimag(v[l]);
            w[N24 * r + N12 + l] = creal(y * v[l]); w[N24 * (r + 1) + N12 + l] = cimag(y * v[l]);
        }
        r += 2;
    }
    for (int k = 0; k < r; k++) {                         /* Householder QR of W (its columns of size ~1 or more) */
        double norm = 0.0, *h = hv[k];
        for (int i = k; i < N24; i++) norm += w[N24 * k + i] * w[N24 * k + i];
        norm = sqrt(norm);
        if (!(norm > 1e-8)) { r = 0; break; }             /* dependent: deflate nothing */
        double alpha = w[N24 * k + k] > 0 ? -norm : norm;
        hh[k] = 0.0;
        for (int i = 0; i < N24; i++) h[i] = i < k ? 0.0 : w[N24 * k + i];
        h[k] -= alpha;
        for (int i = k; i < N24; i++) hh[k] += h[i] * h[i];
        hh[k] = 2.0 / hh[k];
        for (int j = k + 1; j < r; j++) {
            double s = 0.0;
            for (int i = k; i < N24; i++) s += h[i] * w[N24 * j + i];
            s *= hh[k];
            for (int i = k; i < N24; i++) w[N24 * j + i] -= s * h[i];
        }
    }
    if (r == 0) { memcpy(out, c, N24 * N24 * sizeof(double)); return N24; }
    int m = N24 - r;
    double q2[N24 * N24];                                 /* Q2 = H_1 .. H_r [0; I] (24 x m, row-major) */
    memset(q2, 0, sizeof q2);
    for (int j = 0; j < m; j++) q2[m * (r + j) + j] = 1.0;
    for (int k = r - 1; k >= 0; k--) {
        double s[N24] = {0.0};
        for (int i = k; i < N24; i++) for (int j = 0; j < m; j++) s[j] += hv[k][i] * q2[m * i + j];
        for (int j = 0; j < m; j++) s[j] *= hh[k];
        for (int i = k; i < N24; i++) for (int j = 0; j < m; j++) q2[m * i + j] -= s[j] * hv[k][i];
    }
    project(c, q2, m, out);
    return m;
}

static double half_angle(const double *v, int axis, int prismatic) {
    /* v[4][3]: x4 powers (rows) by x5 powers (columns); the best-scaled consecutive pair along axis */
    double best = -1.0, lo = 1.0, hi = 0.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 3; j++) {
            int i2 = axis == 0 ? i + 1 : i, j2 = axis == 0 ? j : j + 1;
            if (i2 > 3 || j2 > 2) continue;
            double a = v[3 * i + j], b = v[3 * i2 + j2];
            if (a * a + b * b > best) { best = a * a + b * b; lo = a; hi = b; }
        }
    return prismatic ? hi / lo : 2.0 * atan2(hi, lo);
}

static void move(double *g, double q, int prismatic) {  /* g <- g Rz(q), or g Tz(q) for a prismatic joint */
    if (prismatic) { for (int i = 0; i < 3; i++) g[4 * i + 3] += q * g[4 * i + 2]; return; }
    double c = cos(q), s = sin(q);
    for (int i = 0; i < 3; i++) { double x = g[4 * i], y = g[4 * i + 1]; g[4 * i] = c * x + s * y; g[4 * i + 1] = c * y - s * x; }
}

/* The chain's pose h at q, and each joint's axis (unit u_i, point a_i: z and origin of the frame before M_i). */
static void chain_axes(const double *q, double *h, double u[6][3], double a[6][3]) {
    memcpy(h, FRAMES, 16 * sizeof(double));
    for (int i = 0; i < 6; i++) {
        for (int k = 0; k < 3; k++) { u[i][k] = h[4 * k + 2]; a[i][k] = h[4 * k + 3]; }
        move(h, q[i], CHAIN_PRISMATIC[i]);
        mul4(h, FRAMES + 16 * (i + 1), h);
    }
}

static void pose_error(const double *T, const double *h, double *e) {   /* [p_t - p; rotation vector of R_t R^T] */
    double r[9];
    for (int i = 0; i < 3; i++) {
        e[i] = T[4 * i + 3] - h[4 * i + 3];
        for (int j = 0; j < 3; j++) r[3 * i + j] = T[4 * i] * h[4 * j] + T[4 * i + 1] * h[4 * j + 1] + T[4 * i + 2] * h[4 * j + 2];
    }
    double vee[3] = {0.5 * (r[7] - r[5]), 0.5 * (r[2] - r[6]), 0.5 * (r[3] - r[1])};
    double sn = sqrt(vee[0] * vee[0] + vee[1] * vee[1] + vee[2] * vee[2]), cs = 0.5 * (r[0] + r[4] + r[8] - 1.0);
    double scale = sn > 1e-12 ? atan2(sn, cs) / sn : 1.0;
    for (int i = 0; i < 3; i++) e[3 + i] = vee[i] * scale;
}

static double polish(const double *T, double *q) {
    double h[16], e[6], jac[36], u[6][3], a[6][3];
    int pivot[6];
    for (int step = 0; step <= NEWTON_STEPS; step++) {
        chain_axes(q, h, u, a);
        pose_error(T, h, e);
        double size = 0.0;
        for (int i = 0; i < 6; i++) size = fabs(e[i]) > size ? fabs(e[i]) : size;
        if (step == NEWTON_STEPS || size < 1e-14) break;
        for (int i = 0; i < 6; i++) {                    /* [u x (p - a); u], or [u; 0] for a prismatic joint */
            double d[3] = {h[3] - a[i][0], h[7] - a[i][1], h[11] - a[i][2]};
            if (CHAIN_PRISMATIC[i]) { for (int k = 0; k < 3; k++) { jac[6 * k + i] = u[i][k]; jac[6 * (3 + k) + i] = 0.0; } }
            else {
                jac[i] = u[i][1] * d[2] - u[i][2] * d[1]; jac[6 + i] = u[i][2] * d[0] - u[i][0] * d[2];
                jac[12 + i] = u[i][0] * d[1] - u[i][1] * d[0];
                for (int k = 0; k < 3; k++) jac[6 * (3 + k) + i] = u[i][k];
            }
        }
        if (!lu(jac, 6, pivot, 0.0)) break;
        lu_solve(jac, 6, pivot, e);
        for (int i = 0; i < 6; i++) q[i] += e[i];
    }
    double worst = 0.0;
    for (int i = 0; i < 6; i++) if (fabs(e[i]) > worst || e[i] != e[i]) worst = e[i] != e[i] ? INFINITY : fabs(e[i]);
    return worst;
}

/* The roots of one ordering appended to q (from ``count``, at most 24, duplicates of earlier ones
 * dropped); *repeated set when two real eigenvalues (nearly) coincide. */
static int solve_ordering(const ordering_t *o, const double T[16], double q[24 * 6], int count, int *repeated) {
    double f[7][16], h[16], m[16], t3[3], mt[16];
    double a[3 * 9 * 14], b[9 * 14], null[6 * 14], solve[8 * 14], minv[16];
    const int *TYPES = o->types;
    frames_of(o, T, f);
    inv4(f[6], minv);
    side(&o->left, f[o->pose_index], 0, a, 27);
    side(&o->right, f[o->pose_index], 1, b, 9);
    if (o->null) { memcpy(null, o->null, sizeof null); memcpy(solve, o->solve, sizeof solve); }
    else {                                                /* B's eight non-constant columns: QR, per pose */
        double x[14 * 8], qm[14 * 14];
        for (int j = 0; j < 8; j++) for (int i = 0; i < 14; i++) x[14 * j + i] = b[14 * (j + 1) + i];
        householder(x, qm);                               /* null: Q's columns 8..13 */
        for (int r = 0; r < 6; r++) for (int c = 0; c < 14; c++) null[14 * r + c] = qm[14 * (8 + r) + c];
        for (int c = 0; c < 14; c++)                      /* solve = R^-1 Q_1^T */
            for (int i = 7; i >= 0; i--) {
                double sum = qm[14 * i + c];
                for (int j = i + 1; j < 8; j++) sum -= x[14 * j + i] * solve[14 * j + c];
                solve[14 * i + c] = sum / x[14 * i + i];
            }
    }
    for (int c = 0; c < 14; c++) a[c] -= b[c];            /* B's constant column moved left */
    double e[3][6][3][3];
    for (int k = 0; k < 3; k++) for (int r = 0; r < 6; r++) for (int i = 0; i < 3; i++) for (int j = 0; j < 3; j++) {
        double sum = 0.0;
        for (int c = 0; c < 14; c++) sum += null[14 * r + c] * a[14 * (9 * k + 3 * i + j) + c];
        e[k][r][i][j] = sum;
    }
    static const double HALF[3][3] = {{1, 0, 1}, {1, 0, -1}, {0, 2, 0}};
    static const double EYE[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const double (*h3)[3] = TYPES[2] ? EYE : HALF, (*h4)[3] = TYPES[3] ? EYE : HALF, (*h5)[3] = TYPES[4] ? EYE : HALF;
    double big[3][N12][N12];
    memset(big, 0, sizeof big);
    double t1[3][6][3][3], t2[3][6][3][3];             /* sum_k,p,w e[k][r][p][w] h3[k][tt] h4[p][i] h5[w][j], one index at a time */
    for (int tt = 0; tt < 3; tt++) for (int r = 0; r < 6; r++) for (int p = 0; p < 3; p++) for (int w = 0; w < 3; w++)
        t1[tt][r][p][w] = h3[0][tt] * e[0][r][p][w] + h3[1][tt] * e[1][r][p][w] + h3[2][tt] * e[2][r][p][w];
    for (int tt = 0; tt < 3; tt++) for (int r = 0; r < 6; r++) for (int i = 0; i < 3; i++) for (int w = 0; w < 3; w++)
        t2[tt][r][i][w] = h4[0][i] * t1[tt][r][0][w] + h4[1][i] * t1[tt][r][1][w] + h4[2][i] * t1[tt][r][2][w];
    for (int tt = 0; tt < 3; tt++) for (int r = 0; r < 6; r++) for (int i = 0; i < 3; i++) for (int j = 0; j < 3; j++) {
        double s = h5[0][j] * t2[tt][r][i][0] + h5[1][j] * t2[tt][r][i][1] + h5[2][j] * t2[tt][r][i][2];
        big[tt][r][3 * i + j] = s;                        /* x4^i x5^j */
        big[tt][6 + r][3 * (i + 1) + j] = s;              /* the six times x4 */
    }
    double ma = MOEBIUS[0], mb = MOEBIUS[1], mc = MOEBIUS[2], md = MOEBIUS[3];
    double weights[3][3] = {{md * md, 2 * mc * md, mc * mc}, {mb * md, ma * md + mb * mc, ma * mc}, {mb * mb, 2 * ma * mb, ma * ma}};
    double n[3][N12 * N12];
    for (int k = 0; k < 3; k++) for (int i = 0; i < N12 * N12; i++) {
        double s = 0.0;
        for (int tt = 0; tt < 3; tt++) s += weights[tt][k] * (&big[tt][0][0])[i];
        n[k][i] = s;
    }
    double lu2[N12 * N12], companion[N24 * N24], wr[N24], wi[N24];
    int pivot[N12];
    memcpy(lu2, n[2], sizeof lu2);
    *repeated = 0;
    if (!lu(lu2, N12, pivot, 0.0)) return count;
    double deflated[N24 * N24];
    int size = o->deflated;
    if (size) {                                           /* Q2^T C Q2 = Q2a^T Q2b + Q2b^T X Q2, X Q2 = -N2^-1 (N0 Q2a + N1 Q2b) */
        const double *q2 = o->deflation;
        double z[N12 * N24];
        for (int i = 0; i < N12; i++)
            for (int j = 0; j < size; j++) {
                double sum = 0.0;
                for (int l = 0; l < N12; l++) sum += n[0][N12 * i + l] * q2[size * l + j] + n[1][N12 * i + l] * q2[size * (N12 + l) + j];
                z[size * i + j] = -sum;
            }
        lu_solve_rows(lu2, N12, pivot, z, size);
        memcpy(deflated, o->deflation_top, size * size * sizeof(double));
        for (int l = 0; l < N12; l++)
            for (int i = 0; i < size; i++) {
                double f = q2[size * (N12 + l) + i];
                for (int j = 0; j < size; j++) deflated[size * i + j] += f * z[size * l + j];
            }
    } else {
        memset(companion, 0, sizeof companion);
        for (int i = 0; i < N12; i++) companion[N24 * i + N12 + i] = 1.0;
        double *x01 = companion + N24 * N12;              /* [X0 X1] = -N2^-1 [N0 N1]: 24 right sides at once */
        for (int i = 0; i < N12; i++)
            for (int j = 0; j < N12; j++) { x01[N24 * i + j] = -n[0][N12 * i + j]; x01[N24 * i + N12 + j] = -n[1][N12 * i + j]; }
        lu_solve_rows(lu2, N12, pivot, x01, N24);
        size = deflate(companion, n, ma, mb, mc, md, deflated);
    }
    if (!eigenvalues(deflated, size, wr, wi)) return count;
    for (int i = 0; i < size; i++)
        for (int j = 0; j < i; j++)
            if (fabs(wi[i]) <= 1e-6 * (1 + fabs(wr[i])) && fabs(wi[j]) <= 1e-6 * (1 + fabs(wr[j]))
                && fabs(wr[i] - wr[j]) <= 1e-6 * (1 + fabs(wr[i]))) *repeated = 1;
    for (int root = 0; root < size && count < 24; root++) {
        double y = wr[root];
        if (fabs(wi[root]) > NEAR_REAL * (1 + fabs(y))) continue;
        double ny[N12 * N12], v[N12];
        int pv[N12];
        double size2 = 0.0;
        for (int i = 0; i < N12 * N12; i++) { ny[i] = n[0][i] + y * n[1][i] + y * y * n[2][i]; size2 += ny[i] * ny[i]; }
        lu(ny, N12, pv, 1e-15 * sqrt(size2) + 1e-300);
        for (int i = 0; i < N12; i++) v[i] = 1.0 + 0.1 * i;
        for (int it = 0; it < 2; it++) {
            lu_solve(ny, N12, pv, v);
            double size = 0.0;
            for (int i = 0; i < N12; i++) size += v[i] * v[i];
            size = sqrt(size);
            for (int i = 0; i < N12; i++) v[i] /= size;
        }
        double x3 = (ma * y + mb) / (mc * y + md);
        double r[6];
        r[2] = TYPES[2] ? x3 : 2.0 * atan2(ma * y + mb, mc * y + md) + o->offset3;
        r[3] = half_angle(v, 0, TYPES[3]);
        r[4] = half_angle(v, 1, TYPES[4]);
        if (!(fabs(r[2]) < 1e6 && fabs(r[3]) < 1e6 && fabs(r[4]) < 1e6)) continue;
        double m45[9], t4[3], t5[3], rhs[14];
        trig(r[2] - o->offset3, TYPES[2], t3); trig(r[3], TYPES[3], t4); trig(r[4], TYPES[4], t5);
        for (int i = 0; i < 3; i++) for (int j = 0; j < 3; j++) m45[3 * i + j] = t4[i] * t5[j];
        for (int c = 0; c < 14; c++) {
            double s = 0.0;
            for (int k = 0; k < 3; k++) for (int mm = 0; mm < 9; mm++) s += t3[k] * a[14 * (9 * k + mm) + c] * m45[mm];
            rhs[c] = s;
        }
        double m12[8];                                    /* B8 m12 = rhs by least squares */
        for (int i = 0; i < 8; i++) { double sum = 0.0; for (int c = 0; c < 14; c++) sum += solve[14 * i + c] * rhs[c]; m12[i] = sum; }
        r[0] = TYPES[0] ? m12[2] : atan2(m12[5], m12[2]);
        r[1] = TYPES[1] ? m12[0] : atan2(m12[1], m12[0]);
        memcpy(h, f[0], sizeof h);
        for (int i = 0; i < 5; i++) { motion(r[i], TYPES[i], m); mul4(h, m, h); mul4(h, f[i + 1], h); }
        inv4(h, h); mul4(h, minv, mt);
        r[5] = atan2(mt[4], mt[0]);
        double *out = q + 6 * count;
        for (int p = 0; p < 6; p++) out[o->joints[p]] = o->sign * r[p];
        if (!(polish(T, out) <= 1e-10)) continue;
        for (int i = 0; i < 6; i++) if (!CHAIN_PRISMATIC[i]) out[i] = PI_ - fmod(fmod(PI_ - out[i], 2 * PI_) + 2 * PI_, 2 * PI_);
        int same = 0;
        for (int k = 0; k < count && !same; k++) {
            double worst = 0.0;
            for (int i = 0; i < 6; i++) {
                double d = out[i] - q[6 * k + i];
                if (!CHAIN_PRISMATIC[i]) d -= 2 * PI_ * nearbyint(d / (2 * PI_));
                if (fabs(d) > worst) worst = fabs(d);
            }
            same = worst < 1e-7;
        }
        if (same) continue;
        count++;
    }
    return count;
}

int PREFIX_ik(const double T[16], double q[24 * 6], int valid[24]) {
    int repeated = 0, count = solve_ordering(&ORDERINGS[0], T, q, 0, &repeated);
    for (int k = 1; k < ORDERING_COUNT && repeated; k++) count = solve_ordering(&ORDERINGS[k], T, q, count, &repeated);
    for (int k = 0; k < 24; k++) valid[k] = k < count;
    return count;
}
"""
