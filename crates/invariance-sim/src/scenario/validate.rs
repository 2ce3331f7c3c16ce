//! The checks of a scenario file that no section makes, with the field path of
//! every mistake; the sections check their own fields ([`PlantKind::check`],
//! [`PlantKind::check_constraint`], `NominalSpec::check`, `ReferenceSpec::check`),
//! the laws' constructors check theirs.

use super::check::{short, Check};
use super::constraints::ConstraintSpec;
use super::plants::PlantKind;
use super::schema::ScenarioFile;
use crate::error::{ScenarioError, SimError};
use crate::simulation::{check_inter_sample_points, MAX_SAMPLES};

/// The kind and the `gamma` of the constraint at `at` on `plant`.
fn check_constraint(
    check: &Check<'_>,
    at: &str,
    c: &ConstraintSpec,
    plant: &dyn PlantKind,
    file_gamma: Option<f64>,
) -> Result<(), ScenarioError> {
    plant.check_constraint(&c.shape, at, check)?;
    check.constraint_gamma(at, c.gamma, file_gamma).map(|_| ())
}

/// Every check of `f` that its sections and constructors do not make, and theirs.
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
                short(f.sampling_interval)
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
                short(f.sampling_interval)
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
    f.nominal.check(check, &f.plant)?;
    f.reference.check(check, p)?;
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
        check_constraint(
            check,
            &format!("constraint[{i}]"),
            c,
            f.plant.kind(),
            f.gamma,
        )?;
    }
    if let Some(limits) = &f.input_limits {
        limits.build(check, "input_limits", f.plant.kind().input_dim())?;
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
            check_constraint(
                check,
                &format!("variant[{i}].constraint[{j}]"),
                c,
                f.plant.kind(),
                f.gamma,
            )?;
        }
        if let Some(limits) = &v.input_limits {
            limits.build(
                check,
                &format!("variant[{i}].input_limits"),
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
