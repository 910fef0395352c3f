/* The paper's closed loop (scenarios/paper.toml) written straightforwardly in C, as the
 * baseline skinbot's speed is measured against (scripts/bench.sh): the inner frame on the
 * 30° plane with Coulomb friction and the paper's disturbance, integrated by RK4 at 1 kHz,
 * under the BLF-fuzzy controller (eq. 35) with the exact zero-order-hold adaptive law.
 * Same model and constants as skinbot (MODEL.md sections 1-5 and 7); prints the e1 ranges,
 * which agree with `skinbot compare` to rounding. Double precision throughout.
 *
 *   cc -O3 -march=native -o paper_loop benches/c/paper_loop.c -lm && ./paper_loop [steps]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static const double M1 = 6.0, R1 = 0.05, LEN = 0.2, K = 1.0, G = 9.81;
static const double K1 = 10.0, K2 = 100.0, B = 0.005, L = 4.0, GAMMA = 3.0, A = 1.5;
static const double SIGMA = 0.6, H = 1e-3;
#define R 7

typedef struct { double v[3]; } v3;

static double alpha_plane;

static void jac(const double q[3], double j[3][3]) {
    double r = K * q[1], sr = sin(q[0]), cr = cos(q[0]), sp = sin(q[2]), cp = cos(q[2]);
    j[0][0] = -r * sr * cp; j[0][1] = K * cr * cp; j[0][2] = -r * sp * cr;
    j[1][0] = r * cr * cp;  j[1][1] = K * sr * cp; j[1][2] = -r * sp * sr;
    j[2][0] = 0.0;          j[2][1] = K * sp;      j[2][2] = r * cp;
}

static void disturbance(double t, double f[3]) {
    double s1 = sin(t);
    f[0] = 0.15 * s1 + 0.12 * sin(1.15 * t + M_PI / 3.0);
    f[1] = 0.20 * s1 + 0.14 * sin(1.5 * t + M_PI / 6.0);
    f[2] = 0.12 * s1 + 0.13 * sin(1.5 * t + M_PI / 4.0);
}

static double sgn(double w) { return w > 0 ? 1.0 : (w < 0 ? -1.0 : 0.0); }

/* y = [q, qd]; dy = [qd, qdd] under torque tau at time t */
static void eom(double t, const double y[6], const double tau[3], double dy[6]) {
    const double *q = y, *qd = y + 3;
    double j[3][3], f[3], net[3];
    jac(q, j);
    disturbance(t, f);
    for (int i = 0; i < 3; i++) f[i] += 0.3 * sgn(qd[i]);
    for (int i = 0; i < 3; i++) net[i] = tau[i] - (j[0][i] * f[0] + j[1][i] * f[1] + j[2][i] * f[2]);
    double r = K * q[1], c = LEN - r + 2.0 * R1, lam = M1 / LEN;
    double in = lam / 3.0 * (r * r * r + c * c * c), ip = lam * K * (r * r - c * c);
    double cq[3] = {ip * qd[1] * qd[0], -ip * 0.5 * (qd[0] * qd[0] + qd[2] * qd[2]), ip * qd[1] * qd[2]};
    double sr = sin(q[0]), cr = cos(q[0]), sa = sin(alpha_plane + q[2]), ca = cos(alpha_plane + q[2]);
    double mg = M1 * G;
    double g[3] = {mg * (R1 - r) * sa * sr, mg * K * sa * cr, mg * (r - R1) * ca * cr};
    double m[3] = {in, M1 * K * K, in};
    for (int i = 0; i < 3; i++) { dy[i] = qd[i]; dy[3 + i] = (net[i] - cq[i] - g[i]) / m[i]; }
}

static void reference(double t, double p[3], double v[3], double a[3]) {
    double w = M_PI / 3.0, ph[3] = {0.0, M_PI / 2.0, 0.0};
    for (int i = 0; i < 3; i++) {
        double s = sin(w * fmod(t, 6.0) + ph[i]), c = cos(w * fmod(t, 6.0) + ph[i]);
        p[i] = 1.0 + 0.5 * s; v[i] = 0.5 * w * c; a[i] = -0.5 * w * w * s;
    }
}

int main(int argc, char **argv) {
    long steps = argc > 1 ? atol(argv[1]) : 20000;
    alpha_plane = M_PI / 6.0;
    double theta[3][R] = {{0}}, centres[R];
    for (int i = 0; i < R; i++) centres[i] = -1.5 + 0.5 * i;
    double decay = exp(-2.0 * A * H), gain = GAMMA * (-expm1(-2.0 * A * H) / (2.0 * A));
    /* the start: x(0) = x_d(0) + [1, -1, 1] mm, xdot(0) = xdot_d(0) */
    double p[3], v[3], a[3], y[6];
    reference(0.0, p, v, a);
    double x0[3] = {p[0] + 1e-3, p[1] - 1e-3, p[2] + 1e-3};
    double rho = hypot(x0[0], x0[1]), rr = hypot(rho, x0[2]);
    y[0] = atan2(x0[1], x0[0]); y[1] = rr / K; y[2] = atan2(x0[2], rho);
    {
        double sr = sin(y[0]), cr = cos(y[0]), sp = sin(y[2]), cp = cos(y[2]), r = K * y[1];
        double ji[3][3] = {{-sr / (r * cp), cr / (r * cp), 0}, {cp * cr / K, cp * sr / K, sp / K},
                           {-sp * cr / r, -sp * sr / r, cp / r}};
        for (int i = 0; i < 3; i++) y[3 + i] = ji[i][0] * v[0] + ji[i][1] * v[1] + ji[i][2] * v[2];
    }
    double emin[3] = {1e300, 1e300, 1e300}, emax[3] = {-1e300, -1e300, -1e300};
    for (long k = 0; k < steps; k++) {
        double t = (double)(k * 1000000L) / 1e9;
        reference(t, p, v, a);
        double j[3][3], x[3], xd[3], e1[3], al[3], ald[3], e2[3];
        jac(y, j);
        double r = K * y[1];
        x[0] = r * cos(y[2]) * cos(y[0]); x[1] = r * cos(y[2]) * sin(y[0]); x[2] = r * sin(y[2]);
        for (int i = 0; i < 3; i++) xd[i] = j[i][0] * y[3] + j[i][1] * y[4] + j[i][2] * y[5];
        for (int i = 0; i < 3; i++) {
            e1[i] = x[i] - p[i];
            al[i] = v[i] - K1 * e1[i];
            ald[i] = a[i] - K1 * (xd[i] - v[i]);
            e2[i] = xd[i] - al[i];
            if (e1[i] < emin[i]) emin[i] = e1[i];
            if (e1[i] > emax[i]) emax[i] = e1[i];
            if (fabs(e1[i]) >= B) { fprintf(stderr, "barrier reached\n"); return 1; }
        }
        /* fuzzy basis over the 12 inputs [x, xdot, alpha, alphadot] (log domain) */
        double in12[12], lw[R], mx = -1e300, xi[R], sum = 0.0;
        for (int i = 0; i < 3; i++) { in12[i] = x[i]; in12[3 + i] = xd[i]; in12[6 + i] = al[i]; in12[9 + i] = ald[i]; }
        for (int i = 0; i < R; i++) {
            double acc = 0.0;
            for (int n = 0; n < 12; n++) { double d = (in12[n] - centres[i]) / SIGMA; acc += d * d; }
            lw[i] = -0.5 * acc;
            if (lw[i] > mx) mx = lw[i];
        }
        for (int i = 0; i < R; i++) { double d = lw[i] - mx; xi[i] = d > -40.0 ? exp(d) : 0.0; sum += xi[i]; }
        for (int i = 0; i < R; i++) xi[i] /= sum;
        double fx[3], tau[3];
        for (int i = 0; i < 3; i++) {
            double phi = 0.0;
            for (int n = 0; n < R; n++) phi += theta[i][n] * xi[n];
            fx[i] = -(K2 + L) * e2[i] - e1[i] / (B * B - e1[i] * e1[i]) - phi;
        }
        for (int i = 0; i < 3; i++) tau[i] = j[0][i] * fx[0] + j[1][i] * fx[1] + j[2][i] * fx[2];
        for (int i = 0; i < 3; i++)
            for (int n = 0; n < R; n++) theta[i][n] = theta[i][n] * decay + e2[i] * xi[n] * gain;
        /* RK4 over one period with tau held */
        double k1[6], k2[6], k3[6], k4[6], yt[6];
        eom(t, y, tau, k1);
        for (int i = 0; i < 6; i++) yt[i] = y[i] + k1[i] * (0.5 * H);
        eom(t + 0.5 * H, yt, tau, k2);
        for (int i = 0; i < 6; i++) yt[i] = y[i] + k2[i] * (0.5 * H);
        eom(t + 0.5 * H, yt, tau, k3);
        for (int i = 0; i < 6; i++) yt[i] = y[i] + k3[i] * H;
        eom(t + H, yt, tau, k4);
        for (int i = 0; i < 6; i++) y[i] += (k1[i] / 6.0 + k2[i] / 3.0 + k3[i] / 3.0 + k4[i] / 6.0) * H;
    }
    printf("e1 x (%.5f, %.5f) y (%.5f, %.5f) z (%.5f, %.5f)\n", emin[0], emax[0], emin[1], emax[1], emin[2], emax[2]);
    printf("e1 exact x (%.17g, %.17g)\n", emin[0], emax[0]);
    return 0;
}
