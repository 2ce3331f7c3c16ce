//! The checks of a scenario file that no constructor makes, with the field path of
//! every mistake; the kinds check their own fields ([`super::PlantKind::check`],
//! [`super::ConstraintKind::check`]), the laws' constructors check theirs.

use super::constraints::ConstraintSpec;
use super::schema::{ForceSpec, InputLimitsSpec, NominalSpec, ReferenceSpec, ScenarioFile};
use crate::error::{ScenarioError, SimError};
use crate::simulation::{check_inter_sample_points, MAX_SAMPLES};
use std::fmt::Debug;
use std::path::Path;

/// Builds the errors of one file.
#[derive(Clone, Copy, Debug)]
pub struct Check<'a> {
    file: &'a Path,
}

impl<'a> Check<'a> {
    /// The checks of `file`.
    pub fn new(file: &'a Path) -> Self {
        Self { file }
    }

    /// `field` = `value` is invalid because of `reason`.
    pub fn invalid(
        &self,
        field: impl Into<String>,
        value: impl Debug,
        reason: impl Into<String>,
    ) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.file.to_path_buf(),
            field: field.into(),
            value: format!("{value:?}"),
            reason: reason.into(),
        }
    }

    /// A vector of `len` finite entries, `>= 0` if `non_negative`.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `field`.
    pub fn vector(
        &self,
        field: &str,
        v: &[f64],
        len: usize,
        non_negative: bool,
    ) -> Result<(), ScenarioError> {
        if v.len() != len {
            return Err(self.invalid(
                field,
                v,
                format!("must have {len} entries (one per axis of the plant)"),
            ));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(self.invalid(field, v, "entries must be finite"));
        }
        if non_negative && v.iter().any(|&x| x < 0.0) {
            return Err(self.invalid(field, v, "entries must be >= 0"));
        }
        Ok(())
    }

    fn times(&self, field: &str, times: &[f64]) -> Result<(), ScenarioError> {
        if times.is_empty() {
            return Err(self.invalid(field, times, "must not be empty"));
        }
        if times.iter().any(|t| !(t.is_finite() && *t >= 0.0)) {
            return Err(self.invalid(field, times, "times must be finite and >= 0"));
        }
        if times.windows(2).any(|w| w[1] <= w[0]) {
            return Err(self.invalid(field, times, "times must be strictly increasing"));
        }
        Ok(())
    }

    fn points(
        &self,
        field: &str,
        times: &[f64],
        points: &[Vec<f64>],
        len: usize,
    ) -> Result<(), ScenarioError> {
        if points.len() != times.len() {
            return Err(self.invalid(
                field,
                points,
                format!("must have one entry per time ({})", times.len()),
            ));
        }
        for (j, p) in points.iter().enumerate() {
            self.vector(&format!("{field}[{j}]"), p, len, false)?;
        }
        Ok(())
    }

    /// The library's rule for `gamma` ([`invariance_control::check_gamma`]), its
    /// message under the field's name.
    fn gamma(&self, field: &str, gamma: f64) -> Result<(), ScenarioError> {
        invariance_control::check_gamma(0, gamma).map_err(|_| {
            self.invalid(
                field,
                gamma,
                format!(
                    "gamma must be finite and <= -{:e} (the braking the plant can always \
                     give on the output, in units of its r-th derivative)",
                    invariance_control::MIN_GAMMA_MAGNITUDE
                ),
            )
        })
    }

    /// The one adapter from a constructor's error to the field it came from: the
    /// constructor's message becomes the reason.
    pub fn constructor(
        &self,
        field: impl Into<String>,
        value: impl Debug,
        error: &SimError,
    ) -> ScenarioError {
        let reason = match error {
            SimError::InvalidParameter { reason, .. } => (*reason).to_string(),
            SimError::Control(invariance_control::Error::InvalidParameter { reason, .. }) => {
                (*reason).to_string()
            }
            other => other.to_string(),
        };
        self.invalid(field, value, reason)
    }

    /// The `gamma` of a constraint at `at`: its own or the file's.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] for a bad or missing `gamma`.
    pub fn constraint_gamma(
        &self,
        at: &str,
        own: Option<f64>,
        file: Option<f64>,
    ) -> Result<f64, ScenarioError> {
        match (own, file) {
            (Some(g), _) => self.gamma(&format!("{at}.gamma"), g).map(|()| g),
            (None, Some(g)) => Ok(g),
            (None, None) => Err(self.invalid(
                format!("{at}.gamma"),
                "missing",
                "set gamma on the constraint or at the top of the file",
            )),
        }
    }

    /// The box of `input_limits` at `field` for a plant of `inputs` inputs, built.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `field.lower`, `field.upper` or `field`.
    pub fn input_limits(
        &self,
        field: &str,
        spec: &InputLimitsSpec,
        inputs: usize,
    ) -> Result<invariance_control::InputLimits, ScenarioError> {
        for (side, v) in [("lower", &spec.lower), ("upper", &spec.upper)] {
            if v.len() != inputs {
                return Err(self.invalid(
                    format!("{field}.{side}"),
                    v,
                    format!("must have {inputs} entries (one per input of the plant)"),
                ));
            }
        }
        invariance_control::InputLimits::new(spec.lower.clone(), spec.upper.clone()).map_err(|e| {
            match e {
                invariance_control::Error::InvalidInputLimits { input, .. } => self.invalid(
                    field,
                    spec,
                    format!(
                        "input {input}: need lower <= upper, no nan, lower < inf and \
                         upper > -inf (an infinite side means no limit there)"
                    ),
                ),
                other => self.invalid(field, spec, other.to_string()),
            }
        })
    }

    fn constraint(
        &self,
        at: &str,
        c: &ConstraintSpec,
        plant: &dyn super::PlantKind,
        file_gamma: Option<f64>,
    ) -> Result<(), ScenarioError> {
        plant.check_constraint(&c.shape, at, self)?;
        self.constraint_gamma(at, c.gamma, file_gamma).map(|_| ())
    }
}

/// A time for messages: `{:?}` keeps denormal and huge numbers short (`1e-320`).
fn seconds(t: f64) -> String {
    format!("{t:?}")
}

/// Every check of `f` that its kinds and constructors do not make.
///
/// # Errors
/// [`ScenarioError::Invalid`] naming the first bad field.
pub fn validate(check: &Check<'_>, f: &ScenarioFile) -> Result<(), ScenarioError> {
    if f.name.trim().is_empty() {
        return Err(check.invalid("name", &f.name, "must not be empty"));
    }
    for (field, value) in [
        ("sampling_interval", f.sampling_interval),
        ("end_time", f.end_time),
    ] {
        if !(value > 0.0 && value.is_finite()) {
            return Err(check.invalid(field, value, "must be a finite time > 0 s"));
        }
    }
    if !f.sampling_interval.is_normal() {
        return Err(check.invalid(
            "sampling_interval",
            f.sampling_interval,
            format!(
                "must be at least {:?} s (a normal number)",
                f64::MIN_POSITIVE
            ),
        ));
    }
    let ratio = f.end_time / f.sampling_interval;
    if ratio < 1.0 || (ratio - ratio.round()).abs() > 1e-6 * ratio.max(1.0) {
        return Err(check.invalid(
            "end_time",
            f.end_time,
            format!(
                "must be a whole number (>= 1) of sampling intervals of {} s",
                seconds(f.sampling_interval)
            ),
        ));
    }
    if ratio > MAX_SAMPLES as f64 {
        return Err(check.invalid(
            "end_time",
            f.end_time,
            format!(
                "gives {} samples of {} s; at most {MAX_SAMPLES} per run",
                if ratio < 1e15 {
                    format!("{ratio:.0}")
                } else {
                    format!("{ratio:e}")
                },
                seconds(f.sampling_interval)
            ),
        ));
    }
    if let Some(g) = f.gamma {
        check.gamma("gamma", g)?;
    }
    if let Some(points) = f.inter_sample_points {
        check_inter_sample_points(points)
            .map_err(|e| check.constructor("inter_sample_points", points, &e))?;
    }
    f.plant.kind().check(check)?;
    let p = f.plant.axes();
    if f.plant.robot().is_some() && !matches!(f.nominal, NominalSpec::CartesianImpedance(_)) {
        return Err(check.invalid(
            "nominal.kind",
            "not cartesian_impedance",
            "a robot plant needs the nominal kind \"cartesian_impedance\"",
        ));
    }
    match &f.nominal {
        NominalSpec::Impedance {
            stiffness,
            damping,
            external_force,
        } => {
            check.vector("nominal.stiffness", stiffness, p, true)?;
            check.vector("nominal.damping", damping, p, true)?;
            match external_force {
                None | Some(ForceSpec::Zero {}) => {}
                Some(ForceSpec::Constant { force }) => {
                    check.vector("nominal.external_force.force", force, p, false)?
                }
                Some(ForceSpec::PiecewiseLinear { times, forces }) => {
                    check.times("nominal.external_force.times", times)?;
                    check.points("nominal.external_force.forces", times, forces, p)?;
                }
            }
        }
        NominalSpec::Pd {
            proportional,
            derivative,
        } => {
            check.vector("nominal.proportional", proportional, p, true)?;
            check.vector("nominal.derivative", derivative, p, true)?;
        }
        NominalSpec::CartesianImpedance(spec) => spec.check(check, f.plant.robot().is_some())?,
        NominalSpec::StateFeedback { gains } => {
            let per_axis = f.plant.kind().state_dim() / p.max(1);
            if gains.len() != per_axis || gains.iter().any(|g| !g.is_finite()) {
                return Err(check.invalid(
                    "nominal.gains",
                    gains,
                    format!("must have {per_axis} finite entries (one per state of an axis)"),
                ));
            }
        }
    }
    match &f.reference {
        ReferenceSpec::Circle {
            centre,
            radius,
            duration,
        } => {
            if p < 2 {
                return Err(check.invalid(
                    "reference.kind",
                    "circle",
                    "a circle needs a plant with at least 2 axes",
                ));
            }
            check.vector("reference.centre", centre, p, false)?;
            if !(radius.is_finite() && *radius >= 0.0) {
                return Err(check.invalid("reference.radius", radius, "must be finite and >= 0"));
            }
            if !(duration.is_finite() && *duration > 0.0) {
                return Err(check.invalid(
                    "reference.duration",
                    duration,
                    "must be a finite time > 0 s",
                ));
            }
        }
        ReferenceSpec::Constant { position } => {
            check.vector("reference.position", position, p, false)?
        }
        ReferenceSpec::PiecewiseLinear { times, positions } => {
            check.times("reference.times", times)?;
            check.points("reference.positions", times, positions, p)?;
        }
    }
    if let Some(x) = &f.initial_state {
        let n = f.plant.kind().state_dim();
        if x.len() != n {
            let layout = if n == 2 * p {
                "positions then velocities"
            } else {
                "positions then their derivatives"
            };
            return Err(check.invalid(
                "initial_state",
                x,
                format!("must have {n} entries: {layout}"),
            ));
        }
        check.vector("initial_state", x, n, false)?;
    }
    for (i, c) in f.constraints.iter().enumerate() {
        check.constraint(&format!("constraint[{i}]"), c, f.plant.kind(), f.gamma)?;
    }
    if let Some(limits) = &f.input_limits {
        check.input_limits("input_limits", limits, f.plant.kind().input_dim())?;
    }
    if let Some(margin) = f.constraint_margin {
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(check.invalid(
                "constraint_margin",
                margin,
                "must be a finite margin >= 0 (in the units of each constraint's h)",
            ));
        }
    }
    if f.variants.is_empty() {
        return Err(check.invalid("variant", "[]", "add at least one [[variant]] with a name"));
    }
    for (i, v) in f.variants.iter().enumerate() {
        let field = format!("variant[{i}].name");
        if v.name.is_empty()
            || !v
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
        {
            return Err(check.invalid(
                field,
                &v.name,
                "must be letters, digits, '-', '_' or '.' (it names output files)",
            ));
        }
        if f.variants[..i].iter().any(|w| w.name == v.name) {
            return Err(check.invalid(field, &v.name, "names must be unique"));
        }
        for (j, c) in v.constraints.iter().enumerate() {
            check.constraint(
                &format!("variant[{i}].constraint[{j}]"),
                c,
                f.plant.kind(),
                f.gamma,
            )?;
        }
        if let Some(limits) = &v.input_limits {
            check.input_limits(
                &format!("variant[{i}].input_limits"),
                limits,
                f.plant.kind().input_dim(),
            )?;
        }
        if f.constraints.len() + v.constraints.len() == 0 {
            return Err(check.invalid(
                format!("variant[{i}].constraint"),
                "[]",
                "the variant has no constraint at all",
            ));
        }
    }
    if f.laws.is_empty() {
        return Err(check.invalid("law", "[]", "add at least one [[law]] with a kind"));
    }
    for (i, law) in f.laws.iter().enumerate() {
        if f.laws[..i].iter().any(|other| other.name() == law.name()) {
            return Err(check.invalid(
                format!("law[{i}].kind"),
                law.name(),
                "each law may appear once",
            ));
        }
        match law.build() {
            Ok(_) => {}
            Err(SimError::Control(invariance_control::Error::InvalidParameter {
                name,
                value,
                reason,
            })) => {
                let field = match name {
                    "alpha_1 + alpha_2" => format!("law[{i}].alpha_1 + law[{i}].alpha_2"),
                    _ => format!("law[{i}].{name}"),
                };
                return Err(check.invalid(field, value, reason));
            }
            Err(e) => return Err(check.invalid(format!("law[{i}]"), law, e.to_string())),
        }
    }
    Ok(())
}
