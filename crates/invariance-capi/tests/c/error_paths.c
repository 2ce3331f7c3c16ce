/*
 * The C API's error paths from C, run under valgrind by scripts/test-c
 * (--error-exitcode=1 --leak-check=full): null handles and buffers, wrong
 * lengths, a handle of another type, a bad URDF path, an unknown law, a moving
 * model stepped without a time, every free of null; then a short filter loop on
 * the Panda whose handles are all freed. Each check compares the status and the
 * start of the message; the program exits non-zero on the first surprise, and
 * valgrind on any invalid access or leak.
 *
 *   error_paths ROBOT.urdf
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "invariance_control.h"

static int failures = 0;

static void expect(IcStatus got, IcStatus want, const char *message_start, const char *what) {
    const char *message = ic_last_error_message();
    if (got != want ||
        (message_start != NULL && strncmp(message, message_start, strlen(message_start)) != 0)) {
        fprintf(stderr, "error_paths: %s: got %s (%s), want %s starting \"%s\"\n", what,
                ic_status_name(got), message, ic_status_name(want),
                message_start != NULL ? message_start : "");
        ++failures;
    }
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: error_paths ROBOT.urdf\n");
        return 2;
    }
    /* Freeing null is nothing. */
    ic_robot_free(NULL);
    ic_motion_free(NULL);
    ic_constraints_free(NULL);
    ic_law_free(NULL);
    ic_filter_free(NULL);
    ic_output_filter_free(NULL);

    /* A bad URDF path: an I/O error naming the path, no robot. */
    IcRobot *robot = NULL;
    expect(ic_robot_from_urdf_file("robots/no-such.urdf", &robot), IC_STATUS_IO,
           "ic_robot_from_urdf_file: cannot read robots/no-such.urdf", "bad URDF path");
    expect(robot == NULL ? IC_STATUS_OK : IC_STATUS_PANIC, IC_STATUS_OK, NULL, "no robot made");
    expect(ic_robot_from_urdf_file(NULL, &robot), IC_STATUS_NULL_POINTER,
           "ic_robot_from_urdf_file: path is a null pointer", "null path");
    expect(ic_robot_from_urdf_file(argv[1], NULL), IC_STATUS_NULL_POINTER,
           "ic_robot_from_urdf_file: robot is a null pointer", "null output");

    /* Null handles. */
    size_t n = 0;
    expect(ic_robot_dof(NULL, &n), IC_STATUS_NULL_POINTER, "ic_robot_dof: robot is a null pointer",
           "null robot");
    double x[14] = {0}, u_nominal[7] = {0}, u[7] = {0};
    expect(ic_filter_step(NULL, x, 6, u_nominal, 3, 1e-3, u, 3), IC_STATUS_NULL_POINTER,
           "ic_filter_step: filter is a null pointer", "null filter");

    /* An unknown law, a parameter of the wrong kind. */
    IcLaw *law = NULL;
    expect(ic_law_new("fast", NULL, 0, &law), IC_STATUS_INVALID_ARGUMENT,
           "ic_law_new: law fast: no law of that name; known: ", "unknown law");
    IcLawParameter lambda = {"lambda", IC_PARAMETER_FLAG, 0.0, NULL, 0, 1};
    expect(ic_law_new("smooth", &lambda, 1, &law), IC_STATUS_INVALID_ARGUMENT,
           "ic_law_new: law smooth: parameter lambda takes a number", "wrong parameter kind");

    /* The paper's planes: wrong lengths, a handle of another type. */
    const double mass[9] = {15, 0, 0, 0, 15, 0, 0, 0, 15};
    const double normals[6] = {1, 0, 0, 0.86, 1, 0};
    const double offsets[2] = {-0.70, -1.0};
    const double gamma = -18.0;
    IcConstraints *planes = NULL;
    expect(ic_constraints_cartesian_robot(3, mass, 8, normals, 6, offsets, 2, &gamma, 1, &planes),
           IC_STATUS_DIMENSION_MISMATCH,
           "ic_constraints_cartesian_robot: mass (dim x dim, row-major): expected length 9, got 8",
           "short mass matrix");
    expect(ic_constraints_cartesian_robot(3, mass, 9, normals, 5, offsets, 2, &gamma, 1, &planes),
           IC_STATUS_DIMENSION_MISMATCH, "ic_constraints_cartesian_robot: normals", "short normals");
    expect(ic_constraints_cartesian_robot(3, mass, 9, normals, 6, offsets, 2, &gamma, 1, &planes),
           IC_STATUS_OK, NULL, "the planes");
    expect(ic_law_new("novel", NULL, 0, &law), IC_STATUS_OK, NULL, "the novel law");
    IcFilter *filter = NULL;
    expect(ic_filter_new(planes, law, NULL, 0, &filter), IC_STATUS_OK, NULL, "the filter");
    expect(ic_filter_new((const IcConstraints *)law, law, NULL, 0, &filter),
           IC_STATUS_WRONG_HANDLE, "ic_filter_new: constraints must be an IcConstraints handle",
           "a law as constraints");
    double state[6] = {0.6, 0.3, 0.0, 0.0, 0.0, 0.0};
    double command[3] = {7, 7, 7};
    expect(ic_filter_step(filter, state, 5, u_nominal, 3, 1e-3, command, 3),
           IC_STATUS_DIMENSION_MISMATCH, "ic_filter_step: x: expected length 6, got 5", "short x");
    expect(ic_filter_step(filter, state, 6, u_nominal, 3, 1e-3, command, 4),
           IC_STATUS_DIMENSION_MISMATCH, "ic_filter_step: u: expected length 3, got 4", "long u");
    expect(ic_filter_step(filter, state, 6, u_nominal, 3, 0.0, command, 3),
           IC_STATUS_INVALID_ARGUMENT, "ic_filter_step: sampling interval", "T_A = 0");
    state[0] = NAN;
    expect(ic_filter_step(filter, state, 6, u_nominal, 3, 1e-3, command, 3),
           IC_STATUS_INVALID_ARGUMENT, "ic_filter_step: ", "NaN state");
    if (command[0] != 7 || command[1] != 7 || command[2] != 7) {
        fprintf(stderr, "error_paths: a failed step wrote the command\n");
        ++failures;
    }
    state[0] = 0.6;
    expect(ic_filter_step(filter, state, 6, u_nominal, 3, 1e-3, command, 3), IC_STATUS_OK, NULL,
           "a step");
    const IcReport *report = NULL;
    expect(ic_filter_report(filter, &report), IC_STATUS_OK, NULL, "the report");
    IcCase cases[1];
    expect(ic_report_cases(report, cases, 1), IC_STATUS_DIMENSION_MISMATCH,
           "ic_report_cases: cases: expected length 2, got 1", "short cases");
    ic_filter_free(filter);
    ic_constraints_free(planes);

    /* The Panda: a moving obstacle needs the time; a short loop frees everything. */
    expect(ic_robot_from_urdf_file(argv[1], &robot), IC_STATUS_OK, NULL, "the Panda");
    expect(ic_robot_dof(robot, &n), IC_STATUS_OK, NULL, "dof");
    size_t hand = 0;
    expect(ic_robot_link_index(robot, "panda_wrist", &hand), IC_STATUS_INVALID_ARGUMENT,
           "ic_robot_link_index: no link named \"panda_wrist\"", "unknown link");
    expect(ic_robot_link_index(robot, "panda_hand", &hand), IC_STATUS_OK, NULL, "the hand");
    double bias[7];
    expect(ic_robot_bias(robot, bias, 7), IC_STATUS_INVALID_ARGUMENT,
           "ic_robot_bias: no state yet", "bias before an update");
    IcConstraints *set = NULL;
    expect(ic_constraints_robot(robot, &set), IC_STATUS_OK, NULL, "robot set");
    IcVec3 origin = {0, 0, 0}, obstacle = {0.5, 0.0, 0.5};
    expect(ic_constraints_add_keep_out_sphere(set, hand, origin, 0.05, obstacle, 0.1, -10.0),
           IC_STATUS_OK, NULL, "a sphere");
    expect(ic_constraints_add_keep_out_sphere(set, 99, origin, 0.05, obstacle, 0.1, -10.0),
           IC_STATUS_DIMENSION_MISMATCH, "ic_constraints_add_keep_out_sphere: link index",
           "a link out of range");
    expect(ic_constraints_add_urdf_joint_limits(set, -5.0, 0.0), IC_STATUS_OK, NULL, "limits");
    const double knots[3] = {0.0, 1.0, 2.0}, coefficients[3] = {0.0, 0.1, 0.1};
    IcMotion *motion = NULL;
    expect(ic_motion_new(knots, 3, coefficients, 3, &motion), IC_STATUS_DIMENSION_MISMATCH,
           "ic_motion_new: coefficients: expected a positive multiple of the 2 pieces",
           "coefficients not split into the pieces");
    expect(ic_motion_new(knots, 2, coefficients, 2, &motion), IC_STATUS_OK, NULL, "a motion");
    double value = 0.0;
    expect(ic_motion_value(motion, 0.5, &value), IC_STATUS_OK, NULL, "its value");
    if (value != 0.05) {
        fprintf(stderr, "error_paths: m(0.5) = %g, want 0.05\n", value);
        ++failures;
    }
    expect(ic_constraints_set_obstacle_motion(set, 0, motion, NULL, NULL), IC_STATUS_OK, NULL,
           "the obstacle moves");
    expect(ic_constraints_set_plane_motion(set, 0, motion), IC_STATUS_INVALID_ARGUMENT,
           "ic_constraints_set_plane_motion: plane motion", "a sphere moved as a plane");
    ic_motion_free(motion);
    expect(ic_filter_new(set, law, NULL, 0, &filter), IC_STATUS_OK, NULL, "the Panda filter");
    ic_constraints_free(set);
    ic_law_free(law);
    ic_robot_free(robot);
    x[3] = -2.0;
    x[5] = 1.8;
    expect(ic_filter_step(filter, x, 14, u_nominal, 7, 1e-3, u, 7), IC_STATUS_TIME_REQUIRED,
           "ic_filter_step: the constraints move", "a moving model without a time");
    for (int k = 0; k < 50; ++k) {
        expect(ic_filter_step_at(filter, 1e-3 * k, x, 14, u_nominal, 7, 1e-3, u, 7), IC_STATUS_OK,
               NULL, "a Panda step");
    }
    double values[15];
    expect(ic_filter_constraint_values(filter, values, 15), IC_STATUS_OK, NULL, "values");
    ic_filter_free(filter);

    if (failures != 0) {
        fprintf(stderr, "error_paths: %d checks failed\n", failures);
        return 1;
    }
    printf("error_paths: every error path gave its status and message\n");
    return 0;
}
