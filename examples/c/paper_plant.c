/*
 * The paper's example through the C API (SPEC 8, scenarios/paper-fig3.toml,
 * variant h1, the novel law): the Cartesian robot M x'' = u, M = 15 kg I3,
 * stepped exactly under zero-order hold, the impedance law (45) following the
 * circle of SPEC 8, the filter between them at T_A = 1 ms.
 *
 *   paper_plant [--samples N] [--log FILE]
 *
 * Prints the metrics of SPEC 8 over the run. With --log, writes one line per
 * sample, "t x1..x6 u_no1..u_no3 u1..u3" with 17 significant digits (which
 * read back to the same doubles), for the check against the Rust library
 * (scripts/test-c runs `cargo run -p invariance-capi --example
 * check_paper_plant` on it). Exits non-zero on any error of the library.
 *
 * Build from the repository root, after `cargo build --release -p invariance-capi`:
 *   gcc -std=c99 -Wall -Werror -Iinclude examples/c/paper_plant.c \
 *       -Ltarget/release -linvariance_capi -lm -o paper_plant
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "invariance_control.h"

#define AXES 3
#define PLANES 4
#define INTERIOR_POINTS 10

static const double MASS = 15.0;               /* kg */
static const double STIFFNESS = 600.0;         /* K_p, N/m */
static const double DAMPING = 80.0;            /* D_p, Ns/m */
static const double SAMPLING_INTERVAL = 1e-3;  /* T_A, s */
static const double DURATION = 60.0;           /* T_end, s */
static const double GAMMA = -18.0;             /* m/s^2 */
static const double PI = 3.14159265358979323846;

/* Planes n^T x + d <= 0: x1 >= 0.57, x2 >= 0.13, x1 <= 0.70 and h1. */
static const double NORMALS[PLANES * AXES] = {
    -1.0, 0.0, 0.0,
    0.0, -1.0, 0.0,
    1.0, 0.0, 0.0,
    0.86, 1.0, 0.0,
};
static const double OFFSETS[PLANES] = {0.57, 0.13, -0.70, -1.0};

static int check(IcStatus status, const char *what) {
    if (status != IC_STATUS_OK) {
        fprintf(stderr, "paper_plant: %s failed (%s): %s\n", what,
                ic_status_name(status), ic_last_error_message());
        return 0;
    }
    return 1;
}

/* SPEC 8: y_des = c + R (sin th, -cos th, 0), th = 2 pi s(t / T_end) with the
 * quintic timing s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, and its derivative. */
static void reference(double t, double position[AXES], double velocity[AXES]) {
    const double centre[AXES] = {0.60, 0.30, 0.0};
    const double radius = 0.15;
    double tau = t / DURATION, s = 0.0, slope = 0.0;
    if (tau >= 1.0) {
        s = 1.0;
    } else if (tau > 0.0) {
        double tau2 = tau * tau, tau3 = tau2 * tau;
        s = tau3 * (10.0 - 15.0 * tau + 6.0 * tau2);
        slope = 30.0 * tau2 * (1.0 - 2.0 * tau + tau2);
    }
    double theta = 2.0 * PI * s;
    double rate = 2.0 * PI * slope / DURATION;
    double sin_theta = sin(theta), cos_theta = cos(theta);
    for (int k = 0; k < AXES; ++k) {
        position[k] = centre[k];
        velocity[k] = 0.0;
    }
    position[0] += radius * sin_theta;
    position[1] -= radius * cos_theta;
    velocity[0] = radius * cos_theta * rate;
    velocity[1] = radius * sin_theta * rate;
}

/* The exact zero-order-hold motion of M x'' = u over s seconds. */
static void plant_at(const double x[2 * AXES], const double u[AXES], double s,
                     double out[2 * AXES]) {
    for (int k = 0; k < AXES; ++k) {
        double acceleration = u[k] / MASS;
        out[k] = x[k] + x[AXES + k] * s + 0.5 * acceleration * s * s;
        out[AXES + k] = x[AXES + k] + acceleration * s;
    }
}

static double worst_plane(const double x[2 * AXES]) {
    double worst = -INFINITY;
    for (int i = 0; i < PLANES; ++i) {
        double h = OFFSETS[i];
        for (int k = 0; k < AXES; ++k) h += NORMALS[i * AXES + k] * x[k];
        if (h > worst) worst = h;
    }
    return worst;
}

int main(int argc, char **argv) {
    long samples = (long)(DURATION / SAMPLING_INTERVAL + 0.5);
    const char *log_path = NULL;
    for (int a = 1; a < argc; ++a) {
        if (strcmp(argv[a], "--samples") == 0 && a + 1 < argc) {
            samples = strtol(argv[++a], NULL, 10);
        } else if (strcmp(argv[a], "--log") == 0 && a + 1 < argc) {
            log_path = argv[++a];
        } else {
            fprintf(stderr, "usage: paper_plant [--samples N] [--log FILE]\n");
            return 2;
        }
    }

    const double mass[AXES * AXES] = {MASS, 0, 0, 0, MASS, 0, 0, 0, MASS};
    const double gamma = GAMMA;
    IcConstraints *planes = NULL;
    IcLaw *law = NULL;
    IcFilter *filter = NULL;
    FILE *log = NULL;
    int ok = check(ic_constraints_cartesian_robot(AXES, mass, AXES * AXES, NORMALS,
                                                  PLANES * AXES, OFFSETS, PLANES,
                                                  &gamma, 1, &planes),
                   "ic_constraints_cartesian_robot") &&
             check(ic_law_new("novel", NULL, 0, &law), "ic_law_new") &&
             check(ic_filter_new(planes, law, NULL, 0, &filter), "ic_filter_new");
    /* The filter holds its own copies: the set and the law can go now. */
    ic_constraints_free(planes);
    ic_law_free(law);
    if (ok && log_path != NULL) {
        log = fopen(log_path, "w");
        if (log == NULL) {
            fprintf(stderr, "paper_plant: cannot write %s\n", log_path);
            ok = 0;
        }
    }

    double x[2 * AXES], position[AXES], velocity[AXES];
    reference(0.0, position, velocity);
    for (int k = 0; k < AXES; ++k) {
        x[k] = position[k];
        x[AXES + k] = 0.0;
    }
    double u_nominal[AXES], u[AXES], previous[AXES] = {0, 0, 0}, next[2 * AXES];
    double worst_violation = 0.0, total_variation = 0.0, squared_tracking = 0.0;
    long corrective = 0, switches = 0, guarantee_lost = 0;
    int was_corrective = 0;
    for (long k = 0; ok && k < samples; ++k) {
        double t = (double)k * SAMPLING_INTERVAL;
        reference(t, position, velocity);
        for (int j = 0; j < AXES; ++j) {
            u_nominal[j] = DAMPING * (velocity[j] - x[AXES + j]) +
                           STIFFNESS * (position[j] - x[j]);
        }
        ok = check(ic_filter_step(filter, x, 2 * AXES, u_nominal, AXES,
                                  SAMPLING_INTERVAL, u, AXES),
                   "ic_filter_step");
        if (!ok) break;
        const IcReport *report = NULL;
        bool holds = false;
        ok = check(ic_filter_report(filter, &report), "ic_filter_report") &&
             check(ic_report_guarantee_holds(report, &holds), "ic_report_guarantee_holds");
        if (!holds) ++guarantee_lost;
        if (log != NULL) {
            fprintf(log, "%.17g", t);
            for (int j = 0; j < 2 * AXES; ++j) fprintf(log, " %.17g", x[j]);
            for (int j = 0; j < AXES; ++j) fprintf(log, " %.17g", u_nominal[j]);
            for (int j = 0; j < AXES; ++j) fprintf(log, " %.17g", u[j]);
            fputc('\n', log);
        }
        /* SPEC 8 metrics: violation at the samples and at 10 interior points. */
        double change = 0.0, jump = 0.0;
        for (int j = 0; j < AXES; ++j) {
            double d = fabs(u[j] - u_nominal[j]);
            if (d > change) change = d;
            jump += fabs(u[j] - previous[j]);
            previous[j] = u[j];
        }
        int is_corrective = change > 1e-9;
        corrective += is_corrective;
        if (k >= 1) {
            switches += is_corrective != was_corrective;
            total_variation += jump;
        }
        was_corrective = is_corrective;
        for (int p = 1; p <= INTERIOR_POINTS + 1; ++p) {
            double s = SAMPLING_INTERVAL * p / (INTERIOR_POINTS + 1);
            plant_at(x, u, s, next);
            double h = worst_plane(next);
            if (h > worst_violation) worst_violation = h;
        }
        plant_at(x, u, SAMPLING_INTERVAL, next);
        memcpy(x, next, sizeof x);
        reference(t + SAMPLING_INTERVAL, position, velocity);
        double e2 = 0.0;
        for (int j = 0; j < AXES; ++j) e2 += (x[j] - position[j]) * (x[j] - position[j]);
        squared_tracking += e2;
    }
    if (log != NULL && fclose(log) != 0) {
        fprintf(stderr, "paper_plant: cannot write %s\n", log_path);
        ok = 0;
    }
    ic_filter_free(filter);
    if (!ok) return 1;

    printf("paper_plant (invariance_control %s): %ld samples of T_A = %g s, law novel, "
           "variant h1\n",
           ic_version(), samples, SAMPLING_INTERVAL);
    printf("  max_violation      %.4e m (samples and %d points between them)\n",
           worst_violation, INTERIOR_POINTS);
    printf("  corrective_steps   %ld\n", corrective);
    printf("  switches           %ld\n", switches);
    printf("  total_variation_u  %.1f N\n", total_variation);
    printf("  rms_tracking       %.4e m\n", sqrt(squared_tracking / (double)samples));
    printf("  guarantee lost at  %ld samples\n", guarantee_lost);
    return 0;
}
