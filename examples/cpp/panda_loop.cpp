// A 1 kHz torque loop on the Panda through the C++ wrapper, shaped like the
// callback of a hardware interface: every millisecond it receives the measured
// joint state and returns joint torques. Inside, a Cartesian impedance law pulls
// the hand along a path that leaves the workspace (below a table plane, beyond a
// side wall, through an obstacle ball); the filter keeps the hand above the table
// and inside the wall, three link spheres outside the ball, the joints inside
// their URDF position and velocity limits and the torques inside the URDF effort
// box. The "hardware" is the arm integrated with the library's own dynamics
// (forward dynamics through the C API, RK4 on four sub-steps per sample).
//
//   panda_loop [--seconds S] [URDF]      (default robots/panda/panda.urdf, 10 s)
//
// Prints the worst constraint value at the samples (positive: a violation), how
// often the filter corrected, the samples where the effort box left the law's
// guarantee unmet, and the percentiles of the callback's time. Exits non-zero on
// any error of the library other than a correction it could not represent (then
// the last torque is held, as a hardware loop would).
//
// Build from the repository root, after `cargo build --release -p invariance-capi`
// (one command):
//   g++ -std=c++17 -Wall -Werror -O2 -Iinclude examples/cpp/panda_loop.cpp
//       -Ltarget/release -linvariance_capi -o panda_loop
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "invariance_control.hpp"

namespace ic = invariance_control;

namespace {

constexpr double kSamplingInterval = 1e-3;  // T_A, s
constexpr int kSubsteps = 4;                // RK4 steps of the plant per sample
constexpr double kGamma = -10.0;            // m/s^2, braking of the hand and link spheres
constexpr double kStiffness = 200.0;        // Cartesian K, N/m
constexpr double kDamping = 40.0;           // Cartesian D, N s/m
constexpr double kPostureStiffness = 5.0;   // N m/rad, holds the redundant arm near q0
constexpr double kJointDamping = 2.0;       // N m s/rad
constexpr double kPi = 3.14159265358979323846;
// The margin of SPEC 12 on every constraint (m, rad or rad/s by kind): on the arm
// the pseudo input drifts within a sample, which Proposition 2 does not cover.
constexpr double kMargin = 1e-4;
const double kMargins[1] = {kMargin};

// The hand's path: from where it starts into a loop (period 4 s) that dips below
// the table (z >= 0.25 m), reaches beyond the wall (y <= 0.25 m) and passes through
// the obstacle ball at (0.5, -0.15, 0.45).
void hand_path(double t, const double start[3], double p[3], double v[3]) {
    const double w = 2.0 * kPi / 4.0;
    const double loop[3] = {0.5, 0.35 * std::sin(w * t), 0.32 - 0.15 * std::sin(w * t)};
    const double loop_rate[3] = {0.0, 0.35 * w * std::cos(w * t), -0.15 * w * std::cos(w * t)};
    // Blend from the start into the loop over the first second (smoothstep).
    const double s = std::min(t, 1.0);
    const double blend = s * s * (3.0 - 2.0 * s);
    const double blend_rate = t < 1.0 ? 6.0 * s * (1.0 - s) : 0.0;
    for (int k = 0; k < 3; ++k) {
        p[k] = start[k] + blend * (loop[k] - start[k]);
        v[k] = blend * loop_rate[k] + blend_rate * (loop[k] - start[k]);
    }
}

ic::Constraints workspace(const ic::Robot &robot) {
    const std::size_t hand = robot.link("panda_hand");
    ic::Constraints set = ic::Constraints::robot(robot);
    set.add_urdf_joint_limits(-5.0, 0.05)    // gamma in rad/s^2, margin in rad
        .add_urdf_velocity_limits(-10.0, 0.8)  // gamma in rad/s^2, fraction of v_max
        .add_plane(hand, ic::vec3(0, 0, 0), ic::vec3(0, 0, -1), -0.25, kGamma)  // z >= 0.25
        .add_plane(hand, ic::vec3(0, 0, 0), ic::vec3(0, 1, 0), 0.25, kGamma);   // y <= 0.25
    for (const char *link : {"panda_link5", "panda_link7", "panda_hand"}) {
        set.add_keep_out_sphere(robot.link(link), ic::vec3(0, 0, 0), 0.06,
                                ic::vec3(0.5, -0.15, 0.45), 0.08, kGamma);
    }
    return set;
}

// The controller: nominal Cartesian impedance, then the safety filter. Every buffer
// is allocated in the constructor; the callback allocates nothing.
class Controller {
public:
    Controller(const ic::Robot &model, ic::Robot kinematics, const std::vector<double> &q0)
        : kinematics_(std::move(kinematics)),
          hand_(kinematics_.link("panda_hand")),
          n_(kinematics_.dof()),
          filter_(workspace(model), ic::Law("novel"), kMargins),
          q0_(q0),
          x_(2 * n_),
          tau_nominal_(n_),
          bias_(n_),
          jacobian_(6 * n_),
          values_(filter_.constraint_count()) {
        const ic::Robot::JointLimits limits = model.joint_limits();
        std::vector<double> lower(n_);
        for (std::size_t j = 0; j < n_; ++j) lower[j] = -limits.effort[j];
        filter_.set_input_limits(lower, limits.effort);
        kinematics_.update(q0, std::vector<double>(n_, 0.0));
        const ic::Robot::Pose pose = kinematics_.frame_pose(hand_);
        std::copy(pose.position.begin(), pose.position.end(), start_);
    }

    // The hardware callback: measured state in, torques out. On a status other
    // than IC_STATUS_OK tau is left as it was: the caller's fallback (here: hold the
    // last torque) applies.
    IcStatus torque_callback(double t, const std::vector<double> &q,
                             const std::vector<double> &qd, std::vector<double> &tau) {
        try {
            kinematics_.update(q, qd);
            kinematics_.point_jacobian(hand_, ic::vec3(0, 0, 0), jacobian_);
            kinematics_.bias(bias_);
            const ic::Robot::Pose pose = kinematics_.frame_pose(hand_);
            double p_des[3], v_des[3], force[3];
            hand_path(t, start_, p_des, v_des);
            for (int r = 0; r < 3; ++r) {
                double v = 0.0;
                for (std::size_t j = 0; j < n_; ++j) v += jacobian_[r * n_ + j] * qd[j];
                force[r] = kStiffness * (p_des[r] - pose.position[r]) + kDamping * (v_des[r] - v);
            }
            for (std::size_t j = 0; j < n_; ++j) {
                double f = 0.0;
                for (int r = 0; r < 3; ++r) f += jacobian_[r * n_ + j] * force[r];
                tau_nominal_[j] = f + bias_[j] + kPostureStiffness * (q0_[j] - q[j]) -
                                  kJointDamping * qd[j];
                x_[j] = q[j];
                x_[n_ + j] = qd[j];
            }
        } catch (const ic::Error &e) {
            return e.status();
        }
        return filter_.try_step(x_, tau_nominal_, kSamplingInterval, tau);
    }

    ic::Filter &filter() { return filter_; }
    std::vector<double> &values() { return values_; }

private:
    ic::Robot kinematics_;
    std::size_t hand_, n_;
    ic::Filter filter_;
    std::vector<double> q0_, x_, tau_nominal_, bias_, jacobian_, values_;
    double start_[3] = {0, 0, 0};
};

// The hardware: the arm under the held torques, RK4 through the C API's dynamics.
class Plant {
public:
    Plant(ic::Robot robot, const std::vector<double> &q0)
        : robot_(std::move(robot)), n_(robot_.dof()), q_(q0), qd_(n_, 0.0),
          stage_q_(n_), stage_qd_(n_), k_q_(4, std::vector<double>(n_)),
          k_qd_(4, std::vector<double>(n_)) {}

    void advance(const std::vector<double> &tau, double interval) {
        const double h = interval / kSubsteps;
        static const double weights[4] = {1.0, 2.0, 2.0, 1.0};
        for (int step = 0; step < kSubsteps; ++step) {
            for (int stage = 0; stage < 4; ++stage) {
                const double a = stage == 0 ? 0.0 : (stage == 3 ? h : 0.5 * h);
                for (std::size_t j = 0; j < n_; ++j) {
                    stage_q_[j] = q_[j] + (stage == 0 ? 0.0 : a * k_q_[stage - 1][j]);
                    stage_qd_[j] = qd_[j] + (stage == 0 ? 0.0 : a * k_qd_[stage - 1][j]);
                }
                robot_.update(stage_q_, stage_qd_);
                robot_.forward_dynamics(tau, k_qd_[stage]);
                k_q_[stage] = stage_qd_;
            }
            for (std::size_t j = 0; j < n_; ++j) {
                double dq = 0.0, dqd = 0.0;
                for (int stage = 0; stage < 4; ++stage) {
                    dq += weights[stage] * k_q_[stage][j];
                    dqd += weights[stage] * k_qd_[stage][j];
                }
                q_[j] += h / 6.0 * dq;
                qd_[j] += h / 6.0 * dqd;
            }
        }
    }

    const std::vector<double> &q() const { return q_; }
    const std::vector<double> &qd() const { return qd_; }

private:
    ic::Robot robot_;
    std::size_t n_;
    std::vector<double> q_, qd_, stage_q_, stage_qd_;
    std::vector<std::vector<double>> k_q_, k_qd_;
};

double percentile(std::vector<double> sorted, double fraction) {
    std::sort(sorted.begin(), sorted.end());
    std::size_t index = static_cast<std::size_t>(fraction * static_cast<double>(sorted.size() - 1));
    return sorted[index];
}

}  // namespace

int main(int argc, char **argv) {
    double seconds = 10.0;
    std::string urdf = "robots/panda/panda.urdf";
    for (int a = 1; a < argc; ++a) {
        if (std::strcmp(argv[a], "--seconds") == 0 && a + 1 < argc) {
            seconds = std::atof(argv[++a]);
        } else if (argv[a][0] != '-') {
            urdf = argv[a];
        } else {
            std::fprintf(stderr, "usage: panda_loop [--seconds S] [URDF]\n");
            return 2;
        }
    }
    try {
        const std::vector<double> q0 = {0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8};
        ic::Robot model = ic::Robot::from_urdf_file(urdf);
        Controller controller(model, ic::Robot::from_urdf_file(urdf), q0);
        Plant plant(std::move(model), q0);
        const long samples = static_cast<long>(seconds / kSamplingInterval + 0.5);
        std::vector<double> tau(q0.size(), 0.0), durations;
        durations.reserve(static_cast<std::size_t>(samples));
        std::vector<double> &values = controller.values();
        double worst = -INFINITY;
        long corrected = 0, guarantee_lost = 0, saturated = 0, failed = 0;
        std::vector<std::size_t> active(values.size());
        for (long k = 0; k < samples; ++k) {
            const double t = static_cast<double>(k) * kSamplingInterval;
            const auto begin = std::chrono::steady_clock::now();
            const IcStatus status = controller.torque_callback(t, plant.q(), plant.qd(), tau);
            const auto end = std::chrono::steady_clock::now();
            durations.push_back(std::chrono::duration<double, std::micro>(end - begin).count());
            if (status == IC_STATUS_CORRECTION_FAILED) {
                // The correction could not be represented at this sample (the
                // message says why): the last torque is held.
                if (failed++ == 0) std::printf("  first failed sample %ld: %s\n", k, ic_last_error_message());
                plant.advance(tau, kSamplingInterval);
                continue;
            }
            if (status != IC_STATUS_OK) {
                std::fprintf(stderr, "panda_loop: sample %ld: %s\n", k, ic_last_error_message());
                return 1;
            }
            ic::Report report = controller.filter().report();
            controller.filter().constraint_values(values);
            worst = std::max(worst, *std::max_element(values.begin(), values.end()));
            corrected += report.active(active) > 0;
            guarantee_lost += !report.guarantee_holds();
            saturated += report.input_saturated();
            plant.advance(tau, kSamplingInterval);
        }
        std::printf("panda_loop (invariance_control %s): %ld samples of T_A = %g s, %zu "
                    "constraints, law novel, URDF effort box\n",
                    ic::version().c_str(), samples, kSamplingInterval, values.size());
        std::printf("  worst constraint value h at the samples %.3e (<= 0: inside; the filter "
                    "enforces h + %g <= 0)\n", worst - kMargin, kMargin);
        std::printf("  corrected samples                      %ld\n", corrected);
        std::printf("  samples with the torque box binding    %ld\n", saturated);
        std::printf("  samples where the guarantee was lost   %ld\n", guarantee_lost);
        std::printf("  samples the filter could not correct   %ld (the last torque held)\n", failed);
        std::printf("  callback time (nominal law + filter), us: p50 %.1f  p90 %.1f  p99 %.1f  "
                    "p99.9 %.1f  max %.1f\n",
                    percentile(durations, 0.5), percentile(durations, 0.9),
                    percentile(durations, 0.99), percentile(durations, 0.999),
                    percentile(durations, 1.0));
    } catch (const ic::Error &e) {
        std::fprintf(stderr, "panda_loop: %s\n", e.what());
        return 1;
    }
    return 0;
}
