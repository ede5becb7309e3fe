/* robotspec's integrators as one C loop over many steps (robotspec/simulate/native_loop.py).
 *
 * The same steps as robotspec/simulate/run.py (its docstring has the equations), line for
 * line: rk4 on (q, qd) and the two work integrals; semi-implicit (symplectic) Euler and the
 * midpoint variational integrator in position-momentum form, their implicit equations solved
 * by the same simplified Newton iteration. The dynamics are the compiled kernels
 * (robotspec/compile/native.py) passed as function pointers: state(q, qd, tau) -> fd, pivots, D, V;
 * torque (the input law's kernel); lagrangian(q, v) -> dL/dq, D. D is solved by Cholesky
 * (D symmetric positive definite), never inverted. This file is fixed text: nothing of a spec
 * or of the command line is in it.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef void (*kernel_t)(const double *, double *);

enum { N, STEPS, FIRST, LAST, STATE_SIZE, FD, PIVOTS, MASS, POTENTIAL, TORQUE_KIND, TORQUE_SIZE, TORQUE_OFFSET,
       LAGRANGIAN_SIZE, DLDQ, LMASS, ITERATIONS, DISSIPATION, LDISSIPATION, METHOD, COUNT_INTS };
/* DISSIPATION, LDISSIPATION: the offsets of the damping and friction force in the state and the
 * Lagrangian kernels' outputs, or -1 without damping or friction */
enum { H, KP, KD, PIVOT_FLOOR, TOLERANCE, COUNT_REALS };
enum { TORQUE_ZERO, TORQUE_GRAVITY, TORQUE_PD, TORQUE_EXPRESSIONS };
enum { RK4, SEMI_IMPLICIT, VARIATIONAL };
enum { OK, EVALUATION_FAILED, DIVERGED, NOT_CONVERGED, NO_MEMORY };

typedef struct {
    const long *ints;
    const double *reals;
    kernel_t state, torque, lagrangian;
    const double *target;
    double *x, *out, *torque_in, *torque_out, *lagrangian_out, *scratch, *factor;
    double *bad;       /* the state (q, qd, tau, t) whose evaluation failed */
} context;

typedef struct {       /* the outputs, one row per step */
    double *t, *q, *qd, *qdd, *tau, *kinetic, *potential, *work_in, *dissipated;
} records;

static int all_finite(const double *x, int n) {
    for (int i = 0; i < n; i++)
        if (!isfinite(x[i])) return 0;
    return 1;
}

static double dot(const double *a, const double *b, int n) {
    double s = 0.0;
    for (int i = 0; i < n; i++) s += a[i] * b[i];
    return s;
}

/* y = A x for the n x n row-major A */
static void multiply(const double *A, const double *x, double *y, int n) {
    for (int i = 0; i < n; i++) y[i] = dot(A + i * n, x, n);
}

/* x = A^-1 b by Cholesky A = L L^T (work: n*n); 0 when A is not positive definite */
static int solve(const double *A, const double *b, double *x, double *L, int n) {
    for (int j = 0; j < n; j++) {
        for (int i = j; i < n; i++) {
            double s = A[i * n + j];
            for (int k = 0; k < j; k++) s -= L[i * n + k] * L[j * n + k];
            if (i == j) {
                if (!(s > 0.0)) return 0;
                L[j * n + j] = sqrt(s);
            } else {
                L[i * n + j] = s / L[j * n + j];
            }
        }
    }
    for (int i = 0; i < n; i++) {
        double s = b[i];
        for (int k = 0; k < i; k++) s -= L[i * n + k] * x[k];
        x[i] = s / L[i * n + i];
    }
    for (int i = n - 1; i >= 0; i--) {
        double s = x[i];
        for (int k = i + 1; k < n; k++) s -= L[k * n + i] * x[k];
        x[i] = s / L[i * n + i];
    }
    return 1;
}

/* tau(t, q, qd) of the input law */
static void input(context *c, double t, const double *q, const double *qd, double *tau) {
    int n = (int)c->ints[N], kind = (int)c->ints[TORQUE_KIND], at = (int)c->ints[TORQUE_OFFSET];
    if (kind == TORQUE_ZERO) {
        for (int i = 0; i < n; i++) tau[i] = 0.0;
        return;
    }
    if (kind == TORQUE_EXPRESSIONS) {
        c->torque_in[0] = t;
        memcpy(c->torque_in + 1, q, n * sizeof(double));
        memcpy(c->torque_in + 1 + n, qd, n * sizeof(double));
    } else {
        memcpy(c->torque_in, q, n * sizeof(double));
    }
    c->torque(c->torque_in, c->torque_out);
    for (int i = 0; i < n; i++) tau[i] = c->torque_out[at + i];
    if (kind == TORQUE_PD)
        for (int i = 0; i < n; i++) tau[i] += c->reals[KP] * (c->target[i] - q[i]) - c->reals[KD] * qd[i];
}

/* the damping and friction force in a kernel's output (``at`` its offset, -1: none) */
static void dissipative(const double *out, long at, double *force, int n) {
    for (int i = 0; i < n; i++) force[i] = at < 0 ? 0.0 : out[at + i];
}

/* the state kernel at (q, qd, tau): c->out holds fd, pivots, D, V; 0 (and c->bad set) when D is not
 * positive definite past the floor or qdd is not finite */
static int evaluate(context *c, double t, const double *q, const double *qd, const double *tau) {
    int n = (int)c->ints[N];
    memcpy(c->x, q, n * sizeof(double));
    memcpy(c->x + n, qd, n * sizeof(double));
    memcpy(c->x + 2 * n, tau, n * sizeof(double));
    c->state(c->x, c->out);
    double smallest = INFINITY;
    for (int i = 0; i < n; i++)
        if (!(c->out[c->ints[PIVOTS] + i] >= smallest)) smallest = c->out[c->ints[PIVOTS] + i];
    if (!(smallest > c->reals[PIVOT_FLOOR]) || !all_finite(c->out + c->ints[FD], n)) {
        memcpy(c->bad, c->x, 3 * n * sizeof(double));
        c->bad[3 * n] = t;
        return 0;
    }
    return 1;
}

/* (qdd, tau, D, V, input power, dissipated power) at one state, as run.py's _forces */
typedef struct { double *qdd, *tau, *D, V, power, lost; } forces;

static int forces_at(context *c, double t, const double *q, const double *qd, forces *f) {
    int n = (int)c->ints[N];
    input(c, t, q, qd, f->tau);
    if (!evaluate(c, t, q, qd, f->tau)) return 0;
    memcpy(f->qdd, c->out + c->ints[FD], n * sizeof(double));
    if (f->D) memcpy(f->D, c->out + c->ints[MASS], n * n * sizeof(double));
    f->V = c->out[c->ints[POTENTIAL]];
    f->power = dot(f->tau, qd, n);
    dissipative(c->out, c->ints[DISSIPATION], c->scratch, n);
    f->lost = dot(c->scratch, qd, n);
    return 1;
}

static void record(records *r, int n, long k, double t, const double *q, const double *qd, const forces *f,
                   double work_in, double dissipated, double *scratch) {
    r->t[k] = t;
    memcpy(r->q + k * n, q, n * sizeof(double));
    memcpy(r->qd + k * n, qd, n * sizeof(double));
    memcpy(r->qdd + k * n, f->qdd, n * sizeof(double));
    memcpy(r->tau + k * n, f->tau, n * sizeof(double));
    multiply(f->D, qd, scratch, n);
    r->kinetic[k] = 0.5 * dot(qd, scratch, n);
    r->potential[k] = f->V;
    r->work_in[k] = work_in;
    r->dissipated[k] = dissipated;
}

/* status: [code, step]; carry: q (n), qd (n), p (n), work in, dissipated, started (the state between calls) */
static long rk4(context *c, records *r, double *carry, long *status, double *w) {
    int n = (int)c->ints[N];
    double h = c->reals[H];
    double *q = carry, *qd = carry + n, *work_in = carry + 3 * n, *dissipated = carry + 3 * n + 1;
    double *q2 = w, *v2 = w + n, *q3 = w + 2 * n, *v3 = w + 3 * n, *q4 = w + 4 * n, *v4 = w + 5 * n;
    double *a1 = w + 6 * n, *a2 = w + 7 * n, *a3 = w + 8 * n, *a4 = w + 9 * n, *tau = w + 10 * n, *other = w + 11 * n;
    double *D = w + 12 * n;
    forces f1 = {a1, tau, D, 0, 0, 0}, f2 = {a2, other, NULL, 0, 0, 0}, f3 = {a3, other, NULL, 0, 0, 0},
           f4 = {a4, other, NULL, 0, 0, 0};
    long k = c->ints[FIRST];
    double t = k * h;
    if (!forces_at(c, t, q, qd, &f1)) { status[0] = EVALUATION_FAILED; status[1] = k; return 0; }
    for (; k < c->ints[LAST]; k++) {
        record(r, n, k, t, q, qd, &f1, *work_in, *dissipated, other);
        for (int i = 0; i < n; i++) { q2[i] = q[i] + 0.5 * h * qd[i]; v2[i] = qd[i] + 0.5 * h * a1[i]; }
        if (!forces_at(c, t + 0.5 * h, q2, v2, &f2)) { status[0] = EVALUATION_FAILED; status[1] = k; return 0; }
        for (int i = 0; i < n; i++) { q3[i] = q[i] + 0.5 * h * v2[i]; v3[i] = qd[i] + 0.5 * h * a2[i]; }
        if (!forces_at(c, t + 0.5 * h, q3, v3, &f3)) { status[0] = EVALUATION_FAILED; status[1] = k; return 0; }
        for (int i = 0; i < n; i++) { q4[i] = q[i] + h * v3[i]; v4[i] = qd[i] + h * a3[i]; }
        if (!forces_at(c, t + h, q4, v4, &f4)) { status[0] = EVALUATION_FAILED; status[1] = k; return 0; }
        for (int i = 0; i < n; i++) {
            q[i] = q[i] + h / 6 * (qd[i] + 2 * v2[i] + 2 * v3[i] + v4[i]);
            qd[i] = qd[i] + h / 6 * (a1[i] + 2 * a2[i] + 2 * a3[i] + a4[i]);
        }
        *work_in += h / 6 * (f1.power + 2 * f2.power + 2 * f3.power + f4.power);
        *dissipated += h / 6 * (f1.lost + 2 * f2.lost + 2 * f3.lost + f4.lost);
        t = (k + 1) * h;
        if (!forces_at(c, t, q, qd, &f1)) { status[0] = EVALUATION_FAILED; status[1] = k + 1; return 0; }
    }
    record(r, n, k, t, q, qd, &f1, *work_in, *dissipated, other);
    return 1;
}

/* |dx| <= TOLERANCE max(1, |x|) (infinity norms), as run.py's _iterate */
static int converged(const double *dx, const double *x, int n, double tolerance) {
    double big = 0.0, scale = 1.0;
    for (int i = 0; i < n; i++) {
        if (fabs(dx[i]) > big) big = fabs(dx[i]);
        if (fabs(x[i]) > scale) scale = fabs(x[i]);
    }
    return big <= tolerance * scale;
}

/* the Lagrangian kernel at (q, v): c->lagrangian_out holds dL/dq and D */
static void lagrangian(context *c, const double *q, const double *v) {
    int n = (int)c->ints[N];
    memcpy(c->x, q, n * sizeof(double));
    memcpy(c->x + n, v, n * sizeof(double));
    c->lagrangian(c->x, c->lagrangian_out);
}

/* one step of either symplectic method from (q, qd, a, D, p) at step k: q and p advanced in place,
 * the step's input work and dissipated work added; 0 with status set when the iteration fails */
static int advance(context *c, long k, double t, double *q, const double *qd, const double *a, const double *D,
                   double *p, double *work_in, double *dissipated, long *status, double *w) {
    int n = (int)c->ints[N], method = (int)c->ints[METHOD];
    double h = c->reals[H], tolerance = c->reals[TOLERANCE];
    double *x = w, *dx = w + n, *rhs = w + 2 * n, *forcing = w + 3 * n, *lost = w + 4 * n, *mid = w + 5 * n,
           *v = w + 6 * n, *p1 = w + 7 * n, *Dv = w + 8 * n;
    const double *gradient = c->lagrangian_out + c->ints[DLDQ], *Dm = c->lagrangian_out + c->ints[LMASS];
    for (int i = 0; i < n; i++) x[i] = method == SEMI_IMPLICIT ? qd[i] + h * a[i] : q[i] + h * qd[i] + 0.5 * h * h * a[i];
    for (long iteration = 0; iteration < c->ints[ITERATIONS]; iteration++) {
        if (method == SEMI_IMPLICIT) {       /* x = v: D(q0) v = p0 + h (dL/dq + F)(q0, v) */
            lagrangian(c, q, x);
            input(c, t, q, x, forcing);
            dissipative(c->lagrangian_out, c->ints[LDISSIPATION], lost, n);
            for (int i = 0; i < n; i++) rhs[i] = p[i] + h * (gradient[i] + forcing[i] - lost[i]);
            if (!solve(D, rhs, dx, c->factor, n)) { status[0] = DIVERGED; status[1] = k; return 0; }
            for (int i = 0; i < n; i++) dx[i] -= x[i];
        } else {                             /* x = q1: p0 + h/2 (dL/dq + F)(q_mid, v) - D(q_mid) v = 0 */
            for (int i = 0; i < n; i++) { mid[i] = 0.5 * (q[i] + x[i]); v[i] = (x[i] - q[i]) / h; }
            lagrangian(c, mid, v);
            input(c, t + 0.5 * h, mid, v, forcing);
            dissipative(c->lagrangian_out, c->ints[LDISSIPATION], lost, n);
            multiply(Dm, v, Dv, n);
            for (int i = 0; i < n; i++) {
                double impulse = 0.5 * h * (gradient[i] + forcing[i] - lost[i]);
                p1[i] = Dv[i] + impulse;
                rhs[i] = p[i] + impulse - Dv[i];
            }
            if (!solve(Dm, rhs, dx, c->factor, n)) { status[0] = DIVERGED; status[1] = k; return 0; }
            for (int i = 0; i < n; i++) dx[i] *= h;
        }
        if (!all_finite(dx, n)) { status[0] = DIVERGED; status[1] = k; return 0; }
        if (converged(dx, x, n, tolerance)) {
            if (method == SEMI_IMPLICIT) {
                multiply(D, x, p, n);
                *work_in += h * dot(forcing, x, n);
                *dissipated += h * dot(lost, x, n);
                for (int i = 0; i < n; i++) q[i] += h * x[i];
            } else {
                for (int i = 0; i < n; i++) dx[i] = x[i] - q[i];
                *work_in += dot(forcing, dx, n);
                *dissipated += dot(lost, dx, n);
                memcpy(q, x, n * sizeof(double));
                memcpy(p, p1, n * sizeof(double));
            }
            return 1;
        }
        for (int i = 0; i < n; i++) x[i] += dx[i];
    }
    status[0] = NOT_CONVERGED;
    status[1] = k;
    return 0;
}

static long symplectic(context *c, records *r, double *carry, long *status, double *w) {
    int n = (int)c->ints[N];
    double h = c->reals[H];
    double *q = carry, *qd = carry + n, *p = carry + 2 * n, *work_in = carry + 3 * n,
           *dissipated = carry + 3 * n + 1, *started = carry + 3 * n + 2;
    double *a = w, *tau = w + n, *zeros = w + 2 * n, *other = w + 3 * n, *D = w + 4 * n, *steps = w + 4 * n + n * n;
    forces f = {a, tau, D, 0, 0, 0};
    for (int i = 0; i < n; i++) zeros[i] = 0.0;
    long k = c->ints[FIRST];
    double t = k * h;
    if (!forces_at(c, t, q, qd, &f)) { status[0] = EVALUATION_FAILED; status[1] = k; return 0; }
    if (*started == 0.0) {
        multiply(D, qd, p, n);
        *started = 1.0;
    }
    for (; k < c->ints[LAST]; k++) {
        record(r, n, k, t, q, qd, &f, *work_in, *dissipated, other);
        if (!advance(c, k, t, q, qd, a, D, p, work_in, dissipated, status, steps)) return 0;
        t = (k + 1) * h;
        if (!evaluate(c, t, q, zeros, zeros)) { status[0] = EVALUATION_FAILED; status[1] = k + 1; return 0; }
        if (!solve(c->out + c->ints[MASS], p, qd, c->factor, n)) {
            status[0] = EVALUATION_FAILED; status[1] = k + 1; return 0;
        }
        if (!forces_at(c, t, q, qd, &f)) { status[0] = EVALUATION_FAILED; status[1] = k + 1; return 0; }
    }
    record(r, n, k, t, q, qd, &f, *work_in, *dissipated, other);
    return 1;
}

/* Integrate steps FIRST..LAST (ints, reals: the enums above; kernels: state, torque, lagrangian;
 * target: the PD target; carry: the state between calls; outputs: t, q, qd, qdd,
 * tau, kinetic, potential, work_in, dissipated; bad: 3n + 1; status: [code, step]). 1 when done. */
long integrate(const long *ints, const double *reals, void **kernels, const double *target, double *carry,
               double **outputs, double *bad, long *status) {
    int n = (int)ints[N];
    context c = {ints, reals, (kernel_t)kernels[0], (kernel_t)kernels[1], (kernel_t)kernels[2], target};
    size_t size = 3 * n + 1 + ints[STATE_SIZE] + 2 * n + 1 + ints[TORQUE_SIZE] + ints[LAGRANGIAN_SIZE] + n + n * n
                  + 32 * n + 2 * n * n;
    double *memory = calloc(size, sizeof(double)), *m = memory;
    if (!memory) { status[0] = NO_MEMORY; return 0; }
    c.x = m; m += 3 * n + 1;
    c.out = m; m += ints[STATE_SIZE];
    c.torque_in = m; m += 2 * n + 1;
    c.torque_out = m; m += ints[TORQUE_SIZE];
    c.lagrangian_out = m; m += ints[LAGRANGIAN_SIZE];
    c.scratch = m; m += n;
    c.factor = m; m += n * n;
    c.bad = bad;
    records r = {outputs[0], outputs[1], outputs[2], outputs[3], outputs[4], outputs[5], outputs[6], outputs[7],
                 outputs[8]};
    status[0] = OK;
    long done = ints[METHOD] == RK4 ? rk4(&c, &r, carry, status, m) : symplectic(&c, &r, carry, status, m);
    free(memory);
    return done;
}
