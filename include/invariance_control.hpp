/*
 * invariance_control.hpp: a C++17 header-only wrapper of the C API
 * (invariance_control.h). Handles are RAII objects that move and do not copy;
 * buffers are passed as Span views (pointer and length) of std::vector,
 * std::array or C arrays; a failed call throws invariance_control::Error with the
 * library's message and status. The step functions also come as try_step /
 * try_step_at, which return the status instead of throwing, for loops that must
 * not throw.
 *
 * Threads: as the C API. An object is not to be used from two threads at once;
 * different objects are independent.
 */
#ifndef INVARIANCE_CONTROL_HPP
#define INVARIANCE_CONTROL_HPP

#include <array>
#include <cstddef>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "invariance_control.h"

namespace invariance_control {

/// A failed call: the status and the library's message (naming the argument).
class Error : public std::runtime_error {
public:
    Error(IcStatus status, const char *message) : std::runtime_error(message), status_(status) {}
    IcStatus status() const noexcept { return status_; }

private:
    IcStatus status_;
};

namespace detail {

inline void check(IcStatus status) {
    if (status != IC_STATUS_OK) {
        throw Error(status, ic_last_error_message());
    }
}

/// Owns one C handle, freed by Free; moves, never copies.
template <class T, void (*Free)(T *)>
class Handle {
public:
    Handle() noexcept = default;
    explicit Handle(T *pointer) noexcept : pointer_(pointer) {}
    Handle(const Handle &) = delete;
    Handle &operator=(const Handle &) = delete;
    Handle(Handle &&other) noexcept : pointer_(std::exchange(other.pointer_, nullptr)) {}
    Handle &operator=(Handle &&other) noexcept {
        if (this != &other) {
            reset();
            pointer_ = std::exchange(other.pointer_, nullptr);
        }
        return *this;
    }
    ~Handle() { reset(); }
    T *get() const noexcept { return pointer_; }

private:
    void reset() noexcept {
        if (pointer_ != nullptr) {
            Free(pointer_);
            pointer_ = nullptr;
        }
    }
    T *pointer_ = nullptr;
};

}  // namespace detail

/// A view of contiguous values: a pointer and a length (std::span of C++20).
template <class T>
class Span {
public:
    constexpr Span() noexcept = default;
    constexpr Span(T *data, std::size_t size) noexcept : data_(data), size_(size) {}
    template <std::size_t N>
    constexpr Span(T (&values)[N]) noexcept : data_(values), size_(N) {}
    /// Any container with data() and size() (std::vector, std::array): a mutable
    /// view of a mutable container.
    template <class C, class U = T,
              class = std::enable_if_t<!std::is_const_v<U> &&
                                       std::is_convertible_v<decltype(std::declval<C &>().data()), T *>>>
    constexpr Span(C &container) noexcept : data_(container.data()), size_(container.size()) {}
    /// A read-only view of any container, a temporary one too (it lives until the
    /// end of the call it is passed to).
    template <class C, class U = T,
              class = std::enable_if_t<std::is_const_v<U> &&
                                       std::is_convertible_v<decltype(std::declval<const C &>().data()), T *>>,
              class = void>
    constexpr Span(const C &container) noexcept
        : data_(container.data()), size_(container.size()) {}
    constexpr T *data() const noexcept { return data_; }
    constexpr std::size_t size() const noexcept { return size_; }
    constexpr T &operator[](std::size_t i) const noexcept { return data_[i]; }

private:
    T *data_ = nullptr;
    std::size_t size_ = 0;
};

/// Three coordinates.
inline IcVec3 vec3(double x, double y, double z) noexcept { return IcVec3{x, y, z}; }

/// The library's version, "MAJOR.MINOR.PATCH".
inline std::string version() { return ic_version(); }

/// A robot arm from a URDF file with the data of one state, for simulation.
class Robot {
public:
    /// The robot in the URDF file `path`.
    static Robot from_urdf_file(const std::string &path) {
        IcRobot *robot = nullptr;
        detail::check(ic_robot_from_urdf_file(path.c_str(), &robot));
        return Robot(robot);
    }

    std::size_t dof() const {
        std::size_t n = 0;
        detail::check(ic_robot_dof(get(), &n));
        return n;
    }
    std::size_t link_count() const {
        std::size_t n = 0;
        detail::check(ic_robot_link_count(get(), &n));
        return n;
    }
    /// The index of the URDF link `name`.
    std::size_t link(const std::string &name) const {
        std::size_t index = 0;
        detail::check(ic_robot_link_index(get(), name.c_str(), &index));
        return index;
    }

    struct JointLimits {
        std::vector<double> lower, upper, velocity, effort;
    };
    /// The URDF limits of every joint.
    JointLimits joint_limits() const {
        std::size_t n = dof();
        JointLimits limits{std::vector<double>(n), std::vector<double>(n),
                           std::vector<double>(n), std::vector<double>(n)};
        detail::check(ic_robot_joint_limits(get(), limits.lower.data(), limits.upper.data(),
                                            limits.velocity.data(), limits.effort.data(), n));
        return limits;
    }

    /// Computes everything at the state (q, q'); the queries below read it.
    void update(Span<const double> q, Span<const double> qd) {
        detail::check(ic_robot_update(get(), q.data(), q.size(), qd.data(), qd.size()));
    }

    struct Pose {
        std::array<double, 3> position;
        /// Row-major; the link's axes are the columns.
        std::array<double, 9> rotation;
    };
    Pose frame_pose(std::size_t link) const {
        Pose pose{};
        detail::check(ic_robot_frame_pose(get(), link, pose.position.data(), 3,
                                          pose.rotation.data(), 9));
        return pose;
    }
    std::array<double, 3> point_position(std::size_t link, IcVec3 point) const {
        std::array<double, 3> p{};
        detail::check(ic_robot_point_position(get(), link, point, p.data(), 3));
        return p;
    }
    /// The 6 x n Jacobian [linear; angular], row-major, into `jacobian` (6 n).
    void point_jacobian(std::size_t link, IcVec3 point, Span<double> jacobian) {
        detail::check(
            ic_robot_point_jacobian(get(), link, point, jacobian.data(), jacobian.size()));
    }
    /// M(q), n x n row-major, into `mass` (n n).
    void mass_matrix(Span<double> mass) const {
        detail::check(ic_robot_mass_matrix(get(), mass.data(), mass.size()));
    }
    /// c(q, q') + g(q) into `bias` (n).
    void bias(Span<double> bias) const {
        detail::check(ic_robot_bias(get(), bias.data(), bias.size()));
    }
    /// q'' = M^-1 (tau - c - g) into `qdd` (n).
    void forward_dynamics(Span<const double> tau, Span<double> qdd) const {
        detail::check(
            ic_robot_forward_dynamics(get(), tau.data(), tau.size(), qdd.data(), qdd.size()));
    }

    IcRobot *get() const noexcept { return handle_.get(); }

private:
    explicit Robot(IcRobot *robot) : handle_(robot) {}
    detail::Handle<IcRobot, ic_robot_free> handle_;
};

/// A piecewise polynomial of time (SPEC 11): knots t_0 < ... < t_K and K pieces of
/// coefficients in ascending powers of t - t_j, one piece after the other.
class Motion {
public:
    Motion(Span<const double> knots, Span<const double> coefficients) {
        IcMotion *motion = nullptr;
        detail::check(ic_motion_new(knots.data(), knots.size(), coefficients.data(),
                                    coefficients.size(), &motion));
        handle_ = detail::Handle<IcMotion, ic_motion_free>(motion);
    }
    double value(double t) const {
        double v = 0.0;
        detail::check(ic_motion_value(get(), t, &v));
        return v;
    }
    const IcMotion *get() const noexcept { return handle_.get(); }

private:
    detail::Handle<IcMotion, ic_motion_free> handle_;
};

/// A constraint model: linear constraints, or constraints on a robot (every add
/// returns the object, so calls chain).
class Constraints {
public:
    /// The paper's planes n_i^T q + offset_i <= 0 on M q'' = u (M: dim x dim
    /// row-major; normals: count x dim row-major; one gamma or one per plane).
    static Constraints cartesian_robot(std::size_t dim, Span<const double> mass,
                                       Span<const double> normals, Span<const double> offsets,
                                       Span<const double> gammas) {
        IcConstraints *set = nullptr;
        detail::check(ic_constraints_cartesian_robot(
            dim, mass.data(), mass.size(), normals.data(), normals.size(), offsets.data(),
            offsets.size(), gammas.data(), gammas.size(), &set));
        return Constraints(set);
    }
    /// c_i^T x + d_i <= 0 on x' = F x + B u (row-major F: n x n, B: n x m).
    static Constraints linear(std::size_t state_dim, std::size_t input_dim,
                              Span<const double> drift, Span<const double> input,
                              Span<const double> normals, Span<const double> offsets,
                              Span<const double> gammas) {
        IcConstraints *set = nullptr;
        detail::check(ic_constraints_linear(state_dim, input_dim, drift.data(), drift.size(),
                                            input.data(), input.size(), normals.data(),
                                            normals.size(), offsets.data(), offsets.size(),
                                            gammas.data(), gammas.size(), &set));
        return Constraints(set);
    }
    /// An empty set on `robot` (it shares the robot's model).
    static Constraints robot(const Robot &robot) {
        IcConstraints *set = nullptr;
        detail::check(ic_constraints_robot(robot.get(), &set));
        return Constraints(set);
    }

    std::size_t count() const {
        std::size_t n = 0;
        detail::check(ic_constraints_count(get(), &n));
        return n;
    }
    Constraints &add_plane(std::size_t link, IcVec3 point, IcVec3 normal, double offset,
                           double gamma) {
        detail::check(ic_constraints_add_plane(get(), link, point, normal, offset, gamma));
        return *this;
    }
    Constraints &add_box(std::size_t link, IcVec3 point, IcVec3 lower, IcVec3 upper,
                         double gamma) {
        detail::check(ic_constraints_add_box(get(), link, point, lower, upper, gamma));
        return *this;
    }
    Constraints &add_keep_out_sphere(std::size_t link, IcVec3 center, double radius,
                                     IcVec3 obstacle_center, double obstacle_radius,
                                     double gamma) {
        detail::check(ic_constraints_add_keep_out_sphere(get(), link, center, radius,
                                                         obstacle_center, obstacle_radius,
                                                         gamma));
        return *this;
    }
    Constraints &add_joint_position_limits(std::size_t joint, double lower, double upper,
                                           double gamma) {
        detail::check(ic_constraints_add_joint_position_limits(get(), joint, lower, upper, gamma));
        return *this;
    }
    Constraints &add_joint_velocity_limit(std::size_t joint, double limit, double gamma) {
        detail::check(ic_constraints_add_joint_velocity_limit(get(), joint, limit, gamma));
        return *this;
    }
    Constraints &add_urdf_joint_limits(double gamma, double margin = 0.0) {
        detail::check(ic_constraints_add_urdf_joint_limits(get(), gamma, margin));
        return *this;
    }
    Constraints &add_urdf_velocity_limits(double gamma, double fraction = 1.0) {
        detail::check(ic_constraints_add_urdf_velocity_limits(get(), gamma, fraction));
        return *this;
    }
    Constraints &add_orientation_cone(std::size_t link, IcVec3 axis, IcVec3 direction,
                                      double angle, double gamma) {
        detail::check(
            ic_constraints_add_orientation_cone(get(), link, axis, direction, angle, gamma));
        return *this;
    }
    Constraints &set_plane_motion(std::size_t row, const Motion &motion) {
        detail::check(ic_constraints_set_plane_motion(get(), row, motion.get()));
        return *this;
    }
    /// A null motion is an axis along which the obstacle does not move.
    Constraints &set_obstacle_motion(std::size_t row, const Motion *x, const Motion *y,
                                     const Motion *z) {
        auto raw = [](const Motion *m) { return m != nullptr ? m->get() : nullptr; };
        detail::check(ic_constraints_set_obstacle_motion(get(), row, raw(x), raw(y), raw(z)));
        return *this;
    }

    IcConstraints *get() const noexcept { return handle_.get(); }

private:
    explicit Constraints(IcConstraints *set) : handle_(set) {}
    detail::Handle<IcConstraints, ic_constraints_free> handle_;
};

/// Named law parameters (they point into the caller's strings and arrays).
struct Parameter {
    static IcLawParameter number(const char *name, double value) noexcept {
        return IcLawParameter{name, IC_PARAMETER_NUMBER, value, nullptr, 0, 0};
    }
    static IcLawParameter numbers(const char *name, Span<const double> values) noexcept {
        return IcLawParameter{name, IC_PARAMETER_NUMBERS, 0.0, values.data(), values.size(), 0};
    }
    static IcLawParameter flag(const char *name, bool value) noexcept {
        return IcLawParameter{name, IC_PARAMETER_FLAG, 0.0, nullptr, 0, value ? 1 : 0};
    }
};

/// A corrective law by its registry name with its parameters, checked here.
class Law {
public:
    explicit Law(const std::string &name, std::initializer_list<IcLawParameter> parameters = {})
        : Law(name, parameters.begin(), parameters.size()) {}
    Law(const std::string &name, const std::vector<IcLawParameter> &parameters)
        : Law(name, parameters.data(), parameters.size()) {}

    /// The names of the laws the library registers.
    static std::vector<std::string> names() {
        std::vector<std::string> out;
        for (std::size_t i = 0; i < ic_law_count(); ++i) {
            const char *name = nullptr;
            detail::check(ic_law_name(i, &name, nullptr));
            out.emplace_back(name);
        }
        return out;
    }

    const IcLaw *get() const noexcept { return handle_.get(); }

private:
    Law(const std::string &name, const IcLawParameter *parameters, std::size_t count) {
        IcLaw *law = nullptr;
        detail::check(ic_law_new(name.c_str(), parameters, count, &law));
        handle_ = detail::Handle<IcLaw, ic_law_free>(law);
    }
    detail::Handle<IcLaw, ic_law_free> handle_;
};

/// What the law did at a filter's last sample: a view into the filter, valid
/// while the filter lives and updated by every step.
class Report {
public:
    explicit Report(const IcReport *report) noexcept : report_(report) {}

    std::size_t constraint_count() const {
        std::size_t n = 0;
        detail::check(ic_report_constraint_count(report_, &n));
        return n;
    }
    /// The active set K into `indices` (capacity: the constraint count suffices);
    /// returns its size.
    std::size_t active(Span<std::size_t> indices) const {
        std::size_t n = 0;
        detail::check(ic_report_active(report_, indices.data(), indices.size(), &n));
        return n;
    }
    std::size_t unenforced(Span<std::size_t> indices) const {
        std::size_t n = 0;
        detail::check(ic_report_unenforced(report_, indices.data(), indices.size(), &n));
        return n;
    }
    void cases(Span<IcCase> cases) const {
        detail::check(ic_report_cases(report_, cases.data(), cases.size()));
    }
    const char *case_label(std::size_t constraint) const {
        const char *label = nullptr;
        detail::check(ic_report_case_label(report_, constraint, &label));
        return label;
    }
    void targets(Span<double> values) const {
        detail::check(ic_report_targets(report_, values.data(), values.size()));
    }
    void nominal_pseudo_inputs(Span<double> values) const {
        detail::check(ic_report_nominal_pseudo_inputs(report_, values.data(), values.size()));
    }
    void shortfall(Span<double> values) const {
        detail::check(ic_report_shortfall(report_, values.data(), values.size()));
    }
    double max_shortfall() const {
        double v = 0.0;
        detail::check(ic_report_max_shortfall(report_, &v));
        return v;
    }
    IcCommandSource command_source() const {
        IcCommandSource source = IC_COMMAND_SOURCE_PASS_THROUGH;
        detail::check(ic_report_command_source(report_, &source));
        return source;
    }
    bool guarantee_holds() const {
        bool holds = false;
        detail::check(ic_report_guarantee_holds(report_, &holds));
        return holds;
    }
    void guarantee_loss(Span<IcGuaranteeLoss> losses) const {
        detail::check(ic_report_guarantee_loss(report_, losses.data(), losses.size()));
    }
    bool input_saturated() const {
        bool saturated = false;
        detail::check(ic_report_input_saturated(report_, &saturated));
        return saturated;
    }
    std::size_t rounds() const {
        std::size_t n = 0;
        detail::check(ic_report_rounds(report_, &n));
        return n;
    }

private:
    const IcReport *report_;
};

/// The safety filter on a constraint model (copied, with a copy of the law).
class Filter {
public:
    /// `margins`: none, one for every constraint, or one per constraint (SPEC 12).
    Filter(const Constraints &constraints, const Law &law, Span<const double> margins = {}) {
        IcFilter *filter = nullptr;
        detail::check(
            ic_filter_new(constraints.get(), law.get(), margins.data(), margins.size(), &filter));
        handle_ = detail::Handle<IcFilter, ic_filter_free>(filter);
    }

    std::size_t state_dim() const { return dimension(0); }
    std::size_t input_dim() const { return dimension(1); }
    std::size_t constraint_count() const { return dimension(2); }
    bool is_time_varying() const {
        bool moves = false;
        detail::check(ic_filter_is_time_varying(get(), &moves));
        return moves;
    }

    /// The box lower <= u <= upper (-INFINITY / INFINITY: no limit on that side).
    void set_input_limits(Span<const double> lower, Span<const double> upper) {
        detail::check(ic_filter_set_input_limits(get(), lower.data(), lower.size(), upper.data(),
                                                 upper.size()));
    }
    void clear_input_limits() { detail::check(ic_filter_clear_input_limits(get())); }

    /// Declares a bound on the model's error (SPEC 14; see IcModelError: the
    /// sources set there add, a zero value is off).
    void set_model_error(const IcModelError &spec) {
        detail::check(ic_filter_set_model_error(get(), &spec));
    }
    /// Removes the declared model error.
    void clear_model_error() { detail::check(ic_filter_set_model_error(get(), nullptr)); }
    /// Predicts through one sample of actuation delay (SPEC 14.3), or stops.
    void set_actuation_delay(bool delayed) {
        detail::check(ic_filter_set_actuation_delay(get(), delayed));
    }
    /// The last sample's bound the law ran on (`eps`) and the bound at the
    /// command it gave (`at_command`), one per constraint each (SPEC 14.6).
    void model_error(Span<double> eps, Span<double> at_command) const {
        if (eps.size() != at_command.size()) {
            throw Error(IC_STATUS_DIMENSION_MISMATCH,
                        "model_error: eps and at_command differ in length");
        }
        detail::check(ic_filter_model_error(get(), eps.data(), at_command.data(), eps.size()));
    }

    /// One sample: writes the command into `u`; throws on failure (u unchanged).
    void step(Span<const double> x, Span<const double> u_nominal, double sampling_interval,
              Span<double> u) {
        detail::check(try_step(x, u_nominal, sampling_interval, u));
    }
    /// One sample at time t, for constraints that move.
    void step_at(double t, Span<const double> x, Span<const double> u_nominal,
                 double sampling_interval, Span<double> u) {
        detail::check(try_step_at(t, x, u_nominal, sampling_interval, u));
    }
    /// As step, returning the status instead of throwing.
    IcStatus try_step(Span<const double> x, Span<const double> u_nominal,
                      double sampling_interval, Span<double> u) noexcept {
        return ic_filter_step(get(), x.data(), x.size(), u_nominal.data(), u_nominal.size(),
                              sampling_interval, u.data(), u.size());
    }
    IcStatus try_step_at(double t, Span<const double> x, Span<const double> u_nominal,
                         double sampling_interval, Span<double> u) noexcept {
        return ic_filter_step_at(get(), t, x.data(), x.size(), u_nominal.data(),
                                 u_nominal.size(), sampling_interval, u.data(), u.size());
    }

    /// The outputs y_i = h_i(x_k) of the last sample (constraint count values).
    void constraint_values(Span<double> values) const {
        detail::check(ic_filter_constraint_values(get(), values.data(), values.size()));
    }
    Report report() {
        const IcReport *report = nullptr;
        detail::check(ic_filter_report(get(), &report));
        return Report(report);
    }

    IcFilter *get() const noexcept { return handle_.get(); }

private:
    std::size_t dimension(int which) const {
        std::size_t d[3] = {0, 0, 0};
        detail::check(ic_filter_dimensions(get(), &d[0], &d[1], &d[2]));
        return d[which];
    }
    detail::Handle<IcFilter, ic_filter_free> handle_;
};

/// The filter on outputs the caller computes: constraints of relative degrees
/// r_i with gamma_i on a plant with `input_dim` inputs.
class OutputFilter {
public:
    OutputFilter(std::size_t input_dim, Span<const std::size_t> relative_degrees,
                 Span<const double> gammas, const Law &law) {
        IcOutputFilter *filter = nullptr;
        detail::check(ic_output_filter_new(input_dim, relative_degrees.data(),
                                           relative_degrees.size(), gammas.data(),
                                           gammas.size(), law.get(), &filter));
        handle_ = detail::Handle<IcOutputFilter, ic_output_filter_free>(filter);
    }

    void set_input_limits(Span<const double> lower, Span<const double> upper) {
        detail::check(ic_output_filter_set_input_limits(get(), lower.data(), lower.size(),
                                                        upper.data(), upper.size()));
    }
    void clear_input_limits() { detail::check(ic_output_filter_clear_input_limits(get())); }

    /// xi: the output states one after the other (sum r_i); a: l x m row-major;
    /// b: l drift terms.
    void step(Span<const double> xi, Span<const double> a, Span<const double> b,
              Span<const double> u_nominal, double sampling_interval, Span<double> u) {
        detail::check(try_step(xi, a, b, u_nominal, sampling_interval, u));
    }
    IcStatus try_step(Span<const double> xi, Span<const double> a, Span<const double> b,
                      Span<const double> u_nominal, double sampling_interval,
                      Span<double> u) noexcept {
        return ic_output_filter_step(get(), xi.data(), xi.size(), a.data(), a.size(), b.data(),
                                     b.size(), u_nominal.data(), u_nominal.size(),
                                     sampling_interval, u.data(), u.size());
    }
    Report report() {
        const IcReport *report = nullptr;
        detail::check(ic_output_filter_report(get(), &report));
        return Report(report);
    }

    IcOutputFilter *get() const noexcept { return handle_.get(); }

private:
    detail::Handle<IcOutputFilter, ic_output_filter_free> handle_;
};

}  // namespace invariance_control

#endif  // INVARIANCE_CONTROL_HPP
