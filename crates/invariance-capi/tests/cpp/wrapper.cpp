// The C++17 wrapper's own behaviour, run by scripts/test-c (also under valgrind):
// a failed call throws invariance_control::Error with the status and the
// library's message, try_step returns the status and leaves the command; handles
// move (the moved-from object holds none) and free once; every wrapper class is
// used once, and the output-level filter gives the state-level filter's command
// on the same outputs of a linear model.
//
//   wrapper ROBOT.urdf
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "invariance_control.hpp"

namespace ic = invariance_control;

namespace {

int failures = 0;

void expect(bool condition, const char *what) {
    if (!condition) {
        std::fprintf(stderr, "wrapper: %s\n", what);
        ++failures;
    }
}

bool starts_with(const char *text, const char *start) {
    return std::strncmp(text, start, std::strlen(start)) == 0;
}

}  // namespace

int main(int argc, char **argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: wrapper ROBOT.urdf\n");
        return 2;
    }
    expect(ic::version() == std::to_string(IC_VERSION_MAJOR) + "." +
                                std::to_string(IC_VERSION_MINOR) + "." +
                                std::to_string(IC_VERSION_PATCH),
           "the library's version is the header's");
    expect(ic::Law::names().size() == ic_law_count() && ic::Law::names()[2] == "novel",
           "the registry's laws");

    // A wall on M q'' = u (the README's example) through the wrapper.
    const std::vector<double> mass = {15, 0, 0, 0, 15, 0, 0, 0, 15};
    const std::vector<double> normal = {1, 0, 0}, offset = {-0.70}, gamma = {-18.0};
    ic::Constraints wall = ic::Constraints::cartesian_robot(3, mass, normal, offset, gamma);
    ic::Filter filter(wall, ic::Law("novel"));
    const std::vector<double> x = {0.6974, 0.3, 0, 0.3, 0, 0}, u_nominal = {100, 0, 0};
    std::vector<double> u(3, 0.0);
    filter.step(x, u_nominal, 1e-3, u);
    ic::Report report = filter.report();
    std::vector<IcCase> cases(1);
    report.cases(cases);
    expect(u[0] < 0.0 && cases[0] == IC_CASE_CASE2B && std::string(report.case_label(0)) == "2b",
           "the wall brakes in case 2b");
    expect(report.guarantee_holds() && report.command_source() == IC_COMMAND_SOURCE_PSEUDO_INVERSE,
           "the report");

    // Errors: an exception with the status and the message; try_step keeps u.
    try {
        filter.step(std::vector<double>(5, 0.0), u_nominal, 1e-3, u);
        expect(false, "a short state throws");
    } catch (const ic::Error &e) {
        expect(e.status() == IC_STATUS_DIMENSION_MISMATCH &&
                   starts_with(e.what(), "ic_filter_step: x: expected length 6, got 5"),
               "the exception carries the status and the message");
    }
    std::vector<double> kept = {7, 7, 7};
    expect(filter.try_step(x, u_nominal, -1.0, kept) == IC_STATUS_INVALID_ARGUMENT &&
               kept[0] == 7,
           "try_step returns the status and leaves the command");
    try {
        ic::Law("smooth", {ic::Parameter::number("lambda", -1.0)});
        expect(false, "a negative pole throws");
    } catch (const ic::Error &e) {
        expect(e.status() == IC_STATUS_INVALID_ARGUMENT && starts_with(e.what(), "ic_law_new: "),
               "a bad law parameter");
    }
    try {
        ic::Robot::from_urdf_file("robots/no-such.urdf");
        expect(false, "a bad path throws");
    } catch (const ic::Error &e) {
        expect(e.status() == IC_STATUS_IO, "a bad URDF path is an I/O error");
    }

    // Moves: the moved-from filter holds no handle, the moved-to one works.
    ic::Filter moved = std::move(filter);
    expect(filter.get() == nullptr && moved.get() != nullptr, "a move takes the handle");
    moved.step(x, u_nominal, 1e-3, u);
    ic::Filter assigned(wall, ic::Law("standard"));
    assigned = std::move(moved);
    expect(assigned.constraint_count() == 1 && assigned.state_dim() == 6, "move assignment");

    // The same wall as a general linear model, and the output-level filter on its
    // outputs (y, y', a = 1/15, b = 0): the same command.
    std::vector<double> drift(36, 0.0), input(18, 0.0);
    for (int i = 0; i < 3; ++i) {
        drift[i * 6 + 3 + i] = 1.0;
        input[(3 + i) * 3 + i] = 1.0 / 15.0;
    }
    const std::vector<double> state_normal = {1, 0, 0, 0, 0, 0};
    ic::Constraints linear = ic::Constraints::linear(6, 3, drift, input, state_normal, offset, gamma);
    ic::Filter state_filter(linear, ic::Law("novel"));
    const std::vector<std::size_t> degrees = {2};
    ic::OutputFilter outputs(3, degrees, gamma, ic::Law("novel"));
    std::vector<double> u_state(3), u_outputs(3);
    state_filter.step(x, u_nominal, 1e-3, u_state);
    const std::vector<double> xi = {x[0] - 0.70, x[3]}, a = {1.0 / 15.0, 0, 0}, b = {0.0};
    outputs.step(xi, a, b, u_nominal, 1e-3, u_outputs);
    expect(u_state == u_outputs, "the output filter gives the state filter's command");
    std::vector<std::size_t> active(1);
    expect(outputs.report().active(active) == 1 && active[0] == 0, "the output filter's report");

    // Input limits, a moving plane on the robot, the robot's queries.
    moved = ic::Filter(wall, ic::Law("novel"));
    moved.set_input_limits(std::vector<double>{-100, -100, -100}, std::vector<double>{100, 100, 100});
    moved.step(x, u_nominal, 1e-3, u);
    expect(u[0] >= -100.0 && moved.report().input_saturated(), "the box bounds the command");
    moved.clear_input_limits();
    ic::Robot robot = ic::Robot::from_urdf_file(argv[1]);
    const std::size_t hand = robot.link("panda_hand");
    ic::Constraints arm = ic::Constraints::robot(robot);
    arm.add_plane(hand, ic::vec3(0, 0, 0), ic::vec3(0, 0, -1), -0.2, -5.0);
    const std::vector<double> knots = {0.0, 1.0}, coefficients = {0.0, 0.1};
    ic::Motion motion(knots, coefficients);
    expect(std::fabs(motion.value(0.5) - 0.05) < 1e-15, "the motion's value");
    arm.set_plane_motion(0, motion).add_urdf_joint_limits(-5.0);
    ic::Filter arm_filter(arm, ic::Law("novel"), std::vector<double>{1e-4});
    expect(arm_filter.is_time_varying() && arm_filter.constraint_count() == 15, "the arm's set");
    std::vector<double> state(14, 0.0), tau(7), tau_nominal(7, 0.0);
    state[3] = -2.0;
    state[5] = 1.8;
    arm_filter.step_at(0.5, state, tau_nominal, 1e-3, tau);
    // A payload range and a relative inertia error on the arm (SPEC 14), with
    // one sample of delay: the bound the law ran on covers the one at its command
    // wherever the report claims the guarantee.
    IcModelError declared = {};
    declared.payload_link = "panda_hand";
    declared.payload_mass = 0.5;
    declared.payload_upper[2] = 0.1;
    declared.relative_inertia = 0.1;
    arm_filter.set_model_error(declared);
    arm_filter.set_actuation_delay(true);
    arm_filter.step_at(0.5, state, tau_nominal, 1e-3, tau);
    std::vector<double> eps(15), at_command(15);
    arm_filter.model_error(eps, at_command);
    bool covered = true;
    for (std::size_t i = 0; i < eps.size(); ++i) covered = covered && at_command[i] <= eps[i];
    expect(eps[0] > 0.0 && (covered || !arm_filter.report().guarantee_holds()),
           "the declared model error");
    arm_filter.clear_model_error();
    arm_filter.set_actuation_delay(false);
    std::vector<double> q(state.begin(), state.begin() + 7), qd(7, 0.0), mass_matrix(49), bias(7),
        qdd(7), jacobian(42);
    robot.update(q, qd);
    robot.mass_matrix(mass_matrix);
    robot.bias(bias);
    robot.forward_dynamics(bias, qdd);
    robot.point_jacobian(hand, ic::vec3(0, 0, 0), jacobian);
    double largest = 0.0;
    for (double v : qdd) largest = std::fmax(largest, std::fabs(v));
    expect(largest < 1e-9, "tau = c + g gives q'' = 0");
    const ic::Robot::Pose pose = robot.frame_pose(hand);
    const std::array<double, 3> p = robot.point_position(hand, ic::vec3(0, 0, 0));
    expect(p == pose.position, "the hand's origin is its frame's position");

    if (failures != 0) {
        std::fprintf(stderr, "wrapper: %d checks failed\n", failures);
        return 1;
    }
    std::printf("wrapper: every check of the C++ wrapper passed\n");
    return 0;
}
