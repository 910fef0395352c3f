/* The paper's closed loop (scenarios/paper.toml) as a tight C program: the baseline skinbot's
 * speed is measured against (scripts/bench.sh, README "Performance"). The inner frame on the
 * 30° plane with Coulomb friction and the paper's disturbance, RK4 at 1 kHz with the torque
 * held, the BLF-fuzzy controller (eq. 35) with the exact zero-order-hold adaptive law, and the
 * run's metrics: e1's range and RMS, the barrier's use, the torques' maxima and total
 * variation, and the RMS of f − Φ (Fig. 7, f from the true plant's Cartesian dynamics). No
 * adhesion monitor. Double precision throughout, the model of MODEL.md sections 1-5 and 7.
 *
 * It computes what skinbot computes, the way skinbot computes it, with nothing else: one sine
 * and cosine of θr and θp a period, the RK4 stages' from those by the angle sum
 * (JointTrig::near), the disturbance's sines as phasors turned from stage to stage and period
 * to period and evaluated afresh every 64 periods (StageDisturbance), one sine and cosine per
 * distinct argument of the reference. It prints the summary's numbers to 17 digits, which
 * agree with `skinbot run scenarios/paper.toml --summary` to rounding.
 *
 *   cc -O3 -ffp-contract=off -o paper_loop benches/c/paper_loop.c -lm && ./paper_loop [steps]
 *
 * (baseline x86-64, as the Rust build targets, and no fused multiply-adds, as Rust never
 * contracts: `-march=native` would let the compiler use FMA and AVX, which skinbot's build
 * does not). */
#define _GNU_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

static const double M1 = 6.0, R1 = 0.05, LEN = 0.2, K = 1.0, G = 9.81;
static const double K1 = 10.0, K2 = 100.0, B = 0.005, L = 4.0, GAMMA = 3.0, A = 1.5;
static const double SIGMA = 0.6, COULOMB = 0.3;
static const uint64_t PERIOD_NS = 1000000, REF_PERIOD_NS = 6000000000;
#define R 7     /* fuzzy rules */
#define NP 4    /* the disturbance's distinct sines */
#define ANCHOR 64

typedef struct { double q[3], sr, cr, sp, cp; } trig;

static void trig_of(const double q[3], trig *t) {
    for (int i = 0; i < 3; i++) t->q[i] = q[i];
    sincos(q[0], &t->sr, &t->cr);
    sincos(q[2], &t->sp, &t->cp);
}

/* sin and cos of d by their series to d^7 and d^6, for |d| <= 1/64 */
static void small_sincos(double d, double *s, double *c) {
    double z = d * d;
    *s = d + d * z * (-1.0 / 6.0 + z * (1.0 / 120.0 + z * (-1.0 / 5040.0)));
    *c = 1.0 + z * (-0.5 + z * (1.0 / 24.0 + z * (-1.0 / 720.0)));
}

/* the trig of q, near the trig of base: by the angle sum */
static void trig_near(const trig *base, const double q[3], trig *t) {
    double dr = q[0] - base->q[0], dp = q[2] - base->q[2];
    if (!(fabs(dr) <= 1.0 / 64.0 && fabs(dp) <= 1.0 / 64.0)) {
        trig_of(q, t);
        return;
    }
    double s, c;
    for (int i = 0; i < 3; i++) t->q[i] = q[i];
    small_sincos(dr, &s, &c);
    t->sr = base->sr * c + base->cr * s;
    t->cr = base->cr * c - base->sr * s;
    small_sincos(dp, &s, &c);
    t->sp = base->sp * c + base->cp * s;
    t->cp = base->cp * c - base->sp * s;
}

static double sin_alpha, cos_alpha, lambda;

static double inertia(double r) {
    double c = LEN - r + R1 + R1;
    return lambda / 3.0 * (r * r * r + c * c * c);
}

static double inertia_prime(double r) {
    double c = LEN - r + R1 + R1;
    return lambda * K * (r * r - c * c);
}

/* G(q) of the paper's potential, sin and cos of α + θp by the angle sum */
static void gravity(const trig *t, double g[3]) {
    double r = K * t->q[1], mg = M1 * G;
    double sa = sin_alpha * t->cp + cos_alpha * t->sp, ca = cos_alpha * t->cp - sin_alpha * t->sp;
    g[0] = mg * (R1 - r) * sa * t->sr;
    g[1] = mg * K * sa * t->cr;
    g[2] = mg * (r - R1) * ca * t->cr;
}

static double sgn(double w) { return w > 0.0 ? 1.0 : (w < 0.0 ? -1.0 : 0.0); }

/* q̈ = M⁻¹ (τ − Jᵀ (f_dis + F_f) − C q̇ − G), Jᵀ f factored */
static void accel(const trig *t, const double qd[3], const double tau[3], const double fdis[3],
                  double qdd[3]) {
    double f[3], g[3];
    for (int i = 0; i < 3; i++) f[i] = fdis[i] + COULOMB * sgn(qd[i]);
    double r = K * t->q[1], a = t->cr * f[0] + t->sr * f[1];
    double jtf[3] = {r * t->cp * (t->cr * f[1] - t->sr * f[0]), K * (t->cp * a + t->sp * f[2]),
                     r * (t->cp * f[2] - t->sp * a)};
    double in = inertia(r), ip = inertia_prime(r);
    double cq[3] = {ip * qd[1] * qd[0], -ip * 0.5 * (qd[0] * qd[0] + qd[2] * qd[2]), ip * qd[1] * qd[2]};
    double m[3] = {in, M1 * K * K, in};
    gravity(t, g);
    for (int i = 0; i < 3; i++) qdd[i] = (tau[i] - jtf[i] - cq[i] - g[i]) / m[i];
}

/* the reference at time ns: one sine and cosine per distinct argument (x and z share theirs) */
static void reference(uint64_t ns, double p[3], double v[3], double a[3]) {
    static const double phase[3] = {0.0, 90.0 * (M_PI / 180.0), 0.0};
    double w = 2.0 * M_PI / ((double)REF_PERIOD_NS / 1e9);
    double arg = w * ((double)(ns % REF_PERIOD_NS) / 1e9);
    double s[3], c[3];
    sincos(phase[0] + arg, &s[0], &c[0]);
    sincos(phase[1] + arg, &s[1], &c[1]);
    s[2] = s[0], c[2] = c[0];
    double aw = 0.5 * w;
    for (int i = 0; i < 3; i++) { p[i] = 1.0 + 0.5 * s[i]; v[i] = aw * c[i]; a[i] = -(aw * w) * s[i]; }
}

/* the disturbance: its distinct sines (ω, φ) and their weights on the axes */
static const double OMEGA[NP] = {1.0, 1.15, 1.5, 1.5};
static double PHASE[NP];
static const double WEIGHT[NP][3] = {{0.15, 0.20, 0.12}, {0.12, 0, 0}, {0, 0.14, 0}, {0, 0, 0.13}};

int main(int argc, char **argv) {
    long steps = argc > 1 ? atol(argv[1]) : 20000;
    PHASE[0] = 0.0, PHASE[1] = M_PI / 3.0, PHASE[2] = M_PI / 6.0, PHASE[3] = M_PI / 4.0;
    sincos(M_PI / 6.0, &sin_alpha, &cos_alpha);
    lambda = M1 / LEN;
    const double h = (double)PERIOD_NS / 1e9;
    double theta[R][3] = {{0}}, centres[R];
    for (int i = 0; i < R; i++) centres[i] = -1.5 + 0.5 * i;
    const double lo = -1.5 - SIGMA * 1000.0, hi = 1.5 + SIGMA * 1000.0, inv_w = 1.0 / SIGMA;
    const double x2 = (A + A) * h, decay = exp(-x2), gain = GAMMA * (-expm1(-x2) / (A + A));
    /* the disturbance's turns to h/2, h and the period */
    double turn[3][NP][2], ph[NP][2] = {{0}};
    for (int k = 0; k < NP; k++) {
        double d[3] = {0.5 * h, h, h};
        for (int j = 0; j < 3; j++) sincos(OMEGA[k] * d[j], &turn[j][k][0], &turn[j][k][1]);
    }
    /* the start: x(0) = x_d(0) + [1, -1, 1] mm, ẋ(0) = ẋ_d(0) */
    double p[3], v[3], a[3], q[3], qd[3];
    reference(0, p, v, a);
    double x0[3] = {p[0] + 1e-3, p[1] - 1e-3, p[2] + 1e-3};
    double rho = hypot(x0[0], x0[1]), rr = hypot(rho, x0[2]);
    q[0] = atan2(x0[1], x0[0]), q[1] = rr / K, q[2] = atan2(x0[2], rho);
    {
        trig t;
        trig_of(q, &t);
        double r = K * q[1], rc = r * t.cp;
        double ji[3][3] = {{-t.sr / rc, t.cr / rc, 0}, {t.cp * t.cr / K, t.cp * t.sr / K, t.sp / K},
                           {-t.sp * t.cr / r, -t.sp * t.sr / r, t.cp / r}};
        for (int i = 0; i < 3; i++) qd[i] = ji[i][0] * v[0] + ji[i][1] * v[1] + ji[i][2] * v[2];
    }
    double emin[3] = {INFINITY, INFINITY, INFINITY}, emax[3] = {-INFINITY, -INFINITY, -INFINITY};
    double esq[3] = {0}, tmax[3] = {0}, ttv[3] = {0}, last_tau[3] = {0}, fsq[3] = {0}, usage = 0.0;
    for (long k = 0; k < steps; k++) {
        uint64_t ns = (uint64_t)k * PERIOD_NS;
        double t = (double)ns / 1e9;
        reference(ns, p, v, a);
        trig tq;
        trig_of(q, &tq);
        /* tracking: x, J, ẋ, e1, α, α̇, e2 */
        double r = K * q[1];
        double j[3][3] = {{-r * tq.sr * tq.cp, K * tq.cr * tq.cp, -r * tq.sp * tq.cr},
                          {r * tq.cr * tq.cp, K * tq.sr * tq.cp, -r * tq.sp * tq.sr},
                          {0.0, K * tq.sp, r * tq.cp}};
        double x[3] = {r * tq.cp * tq.cr, r * tq.cp * tq.sr, r * tq.sp};
        double xd[3], e1[3], al[3], ald[3], e2[3];
        for (int i = 0; i < 3; i++) {
            xd[i] = j[i][0] * qd[0] + j[i][1] * qd[1] + j[i][2] * qd[2];
            e1[i] = x[i] - p[i];
            al[i] = v[i] - K1 * e1[i];
            ald[i] = a[i] - K1 * (xd[i] - v[i]);
            e2[i] = xd[i] - al[i];
            if (!(fabs(e1[i]) < B)) { fprintf(stderr, "barrier reached\n"); return 1; }
        }
        /* the fuzzy basis over the 12 inputs [x, ẋ, α, α̇], in the log domain */
        double in12[12], lw[R] = {0}, mx = -INFINITY, xi[R], sum = 0.0;
        for (int i = 0; i < 3; i++) { in12[i] = x[i]; in12[3 + i] = xd[i]; in12[6 + i] = al[i]; in12[9 + i] = ald[i]; }
        for (int n = 0; n < 12; n++) {
            double xc = !(in12[n] >= lo) ? lo : (in12[n] > hi ? hi : in12[n]);
            for (int i = 0; i < R; i++) { double d = (xc - centres[i]) * inv_w; lw[i] += d * d; }
        }
        for (int i = 0; i < R; i++) { lw[i] = -0.5 * lw[i]; if (lw[i] > mx) mx = lw[i]; }
        for (int i = 0; i < R; i++) {
            double d = lw[i] - mx;
            xi[i] = d == 0.0 ? 1.0 : (d > -40.0 ? exp(d) : 0.0);
            sum += xi[i];
        }
        for (int i = 0; i < R; i++) xi[i] /= sum;
        /* eq. (35) and the torque */
        double fx[3], tau[3], phi[3];
        for (int i = 0; i < 3; i++) {
            phi[i] = 0.0;
            for (int n = 0; n < R; n++) phi[i] += theta[n][i] * xi[n];
            fx[i] = -(K2 + L) * e2[i] + -e1[i] / (B * B - e1[i] * e1[i]) - phi[i];
        }
        for (int i = 0; i < 3; i++) tau[i] = j[0][i] * fx[0] + j[1][i] * fx[1] + j[2][i] * fx[2];
        /* eq. (37) over one period */
        for (int n = 0; n < R; n++)
            for (int i = 0; i < 3; i++) {
                double w = theta[n][i] * decay + e2[i] * xi[n] * gain;
                theta[n][i] = fabs(w) < 1e-15 ? 0.0 : w;
            }
        /* f of the true plant (Mx α̇ + Cx α + Gx by matrix-vector products) and F_f, for Fig. 7 */
        {
            double rc = r * tq.cp, rd = K * qd[1], wr = qd[0], wp = qd[2];
            double ji[3][3] = {{-tq.sr / rc, tq.cr / rc, 0}, {tq.cp * tq.cr / K, tq.cp * tq.sr / K, tq.sp / K},
                               {-tq.sp * tq.cr / r, -tq.sp * tq.sr / r, tq.cp / r}};
            double sr = tq.sr, cr = tq.cr, sp = tq.sp, cp = tq.cp;
            double jd[3][3] = {
                {-rd * sr * cp - r * wr * cr * cp + r * wp * sr * sp, -K * (wr * sr * cp + wp * cr * sp),
                 -rd * sp * cr - r * wp * cp * cr + r * wr * sp * sr},
                {rd * cr * cp - r * wr * sr * cp - r * wp * cr * sp, K * (wr * cr * cp - wp * sr * sp),
                 -rd * sp * sr - r * wp * cp * sr - r * wr * sp * cr},
                {0.0, K * wp * cp, rd * cp - r * wp * sp}};
            double u[3], w[3], jdu[3], jijdu[3], g[3], joint[3], ff[3];
            double m[3] = {inertia(r), M1 * K * K, inertia(r)}, hh = inertia_prime(r) * 0.5;
            for (int i = 0; i < 3; i++) {
                u[i] = ji[i][0] * al[0] + ji[i][1] * al[1] + ji[i][2] * al[2];
                w[i] = ji[i][0] * ald[0] + ji[i][1] * ald[1] + ji[i][2] * ald[2];
            }
            for (int i = 0; i < 3; i++) jdu[i] = jd[i][0] * u[0] + jd[i][1] * u[1] + jd[i][2] * u[2];
            for (int i = 0; i < 3; i++) jijdu[i] = ji[i][0] * jdu[0] + ji[i][1] * jdu[1] + ji[i][2] * jdu[2];
            double cu[3] = {hh * qd[1] * u[0] + hh * wr * u[1], -hh * wr * u[0] - hh * wp * u[2],
                            hh * wp * u[1] + hh * qd[1] * u[2]};
            gravity(&tq, g);
            for (int i = 0; i < 3; i++) joint[i] = cu[i] - m[i] * jijdu[i] + g[i] + m[i] * w[i];
            for (int i = 0; i < 3; i++) {
                ff[i] = -(ji[0][i] * joint[0] + ji[1][i] * joint[1] + ji[2][i] * joint[2]) - COULOMB * sgn(qd[i]);
                double d = ff[i] - phi[i];
                fsq[i] += d * d;
            }
        }
        /* the run's metrics */
        double u = 0.0;
        for (int i = 0; i < 3; i++) {
            if (e1[i] < emin[i]) emin[i] = e1[i];
            if (e1[i] > emax[i]) emax[i] = e1[i];
            esq[i] += e1[i] * e1[i];
            double ui = fabs(e1[i]) / B;
            if (ui > u) u = ui;
            if (fabs(tau[i]) > tmax[i]) tmax[i] = fabs(tau[i]);
            if (k > 0) ttv[i] += fabs(tau[i] - last_tau[i]);
            last_tau[i] = tau[i];
        }
        if (u > usage) usage = u;
        /* the disturbance at t, t + h/2 and t + h */
        if (k % ANCHOR == 0) {
            for (int n = 0; n < NP; n++) sincos(OMEGA[n] * t + PHASE[n], &ph[n][0], &ph[n][1]);
        } else {
            for (int n = 0; n < NP; n++) {
                double s = ph[n][0], c = ph[n][1];
                ph[n][0] = s * turn[2][n][1] + c * turn[2][n][0];
                ph[n][1] = c * turn[2][n][1] - s * turn[2][n][0];
            }
        }
        double fd[3][3] = {{0}};
        for (int n = 0; n < NP; n++) {
            double sn[3] = {ph[n][0], ph[n][0] * turn[0][n][1] + ph[n][1] * turn[0][n][0],
                            ph[n][0] * turn[1][n][1] + ph[n][1] * turn[1][n][0]};
            for (int s = 0; s < 3; s++)
                for (int i = 0; i < 3; i++) fd[s][i] += WEIGHT[n][i] * sn[s];
        }
        /* RK4 over the period with τ held, the stages' trig from q's */
        double k1[6], k2[6], k3[6], k4[6], y[6], yt[6];
        trig ts;
        for (int i = 0; i < 3; i++) { y[i] = q[i]; y[3 + i] = qd[i]; }
        for (int i = 0; i < 3; i++) k1[i] = qd[i];
        accel(&tq, qd, tau, fd[0], k1 + 3);
        for (int i = 0; i < 6; i++) yt[i] = y[i] + k1[i] * (0.5 * h);
        trig_near(&tq, yt, &ts);
        for (int i = 0; i < 3; i++) k2[i] = yt[3 + i];
        accel(&ts, yt + 3, tau, fd[1], k2 + 3);
        for (int i = 0; i < 6; i++) yt[i] = y[i] + k2[i] * (0.5 * h);
        trig_near(&tq, yt, &ts);
        for (int i = 0; i < 3; i++) k3[i] = yt[3 + i];
        accel(&ts, yt + 3, tau, fd[1], k3 + 3);
        for (int i = 0; i < 6; i++) yt[i] = y[i] + k3[i] * h;
        trig_near(&tq, yt, &ts);
        for (int i = 0; i < 3; i++) k4[i] = yt[3 + i];
        accel(&ts, yt + 3, tau, fd[2], k4 + 3);
        for (int i = 0; i < 6; i++)
            y[i] = y[i] + (k1[i] * (1.0 / 6.0) + k2[i] * (1.0 / 3.0) + k3[i] * (1.0 / 3.0) + k4[i] * (1.0 / 6.0)) * h;
        for (int i = 0; i < 3; i++) { q[i] = y[i]; qd[i] = y[3 + i]; }
    }
    printf("steps %ld\n", steps);
    for (int i = 0; i < 3; i++)
        printf("axis %d: e1 %.17g %.17g rms %.17g tau_max %.17g tau_tv %.17g f-phi_rms %.17g\n", i, emin[i],
               emax[i], sqrt(esq[i] / steps), tmax[i], ttv[i], sqrt(fsq[i] / steps));
    printf("barrier_usage_max %.17g\n", usage);
    return 0;
}
