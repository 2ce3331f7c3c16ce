/*
 * The smallest use of the C API (the README's example): the paper's Cartesian
 * robot 2.6 mm in front of the wall x1 <= 0.70, moving towards it at 0.3 m/s and
 * pushed on by 100 N. The filter brakes (case 2b of (26)). Exits non-zero if not.
 *
 *   gcc -std=c99 -Wall -Werror -Iinclude examples/c/wall.c \
 *       -Ltarget/release -linvariance_capi -o wall
 */
#include <stdio.h>

#include "invariance_control.h"

int main(void) {
    /* M q'' = u with M = 15 kg I3; the wall x1 <= 0.70 as x1 - 0.70 <= 0, gamma = -18. */
    const double mass[9] = {15, 0, 0, 0, 15, 0, 0, 0, 15};
    const double normal[3] = {1, 0, 0}, offset = -0.70, gamma = -18.0;
    IcConstraints *wall = NULL;
    IcLaw *law = NULL;
    IcFilter *filter = NULL;
    double x[6] = {0.6974, 0.3, 0, 0.3, 0, 0}, u_nominal[3] = {100, 0, 0}, u[3] = {0, 0, 0};
    IcStatus status = ic_constraints_cartesian_robot(3, mass, 9, normal, 3, &offset, 1, &gamma, 1, &wall);
    if (status == IC_STATUS_OK) status = ic_law_new("novel", NULL, 0, &law); /* any registered law */
    if (status == IC_STATUS_OK) status = ic_filter_new(wall, law, NULL, 0, &filter);
    if (status == IC_STATUS_OK) status = ic_filter_step(filter, x, 6, u_nominal, 3, 1e-3, u, 3);
    const IcReport *report = NULL;
    IcCase cases[1] = {IC_CASE_NONE};
    if (status == IC_STATUS_OK) status = ic_filter_report(filter, &report);
    if (status == IC_STATUS_OK) status = ic_report_cases(report, cases, 1);
    if (status != IC_STATUS_OK) fprintf(stderr, "wall: %s\n", ic_last_error_message());
    ic_filter_free(filter); /* the filter kept its own copies of the wall and the law */
    ic_law_free(law);
    ic_constraints_free(wall);
    if (status != IC_STATUS_OK) return 1;
    printf("u = (%.3f, %.3f, %.3f) N, case %s\n", u[0], u[1], u[2],
           cases[0] == IC_CASE_CASE2B ? "2b" : "other");
    return u[0] < 0.0 && cases[0] == IC_CASE_CASE2B ? 0 : 1; /* it brakes */
}
