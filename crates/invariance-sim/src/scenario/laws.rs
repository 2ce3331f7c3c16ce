//! The laws a scenario compares. Adding a law is a variant of [`LawSpec`], its
//! arm in [`LawSpec::build`] and in [`LawSpec::name`] (tied to the law's own
//! [`CorrectiveLaw::name`] by a test) and an example in [`LawSpec::examples`].

use super::tagged::tagged_value;
use crate::error::SimError;
use invariance_control::{
    CbfQpLaw, ChatteringReductionLaw, CorrectiveLaw, EulerLookAheadLaw, SmoothBrakingLaw,
    StandardLaw,
};
use serde::Deserialize;

/// The name of the unfiltered run (`u = u_no`) in files and reports.
pub const UNFILTERED: &str = "unfiltered";

/// Law kinds read under their new name until 0.2, `(as written, read as)`, each
/// with a warning in [`super::Scenario::warnings`].
pub const DEPRECATED_KINDS: [(&str, &str); 1] = [("nominal", UNFILTERED)];

/// Reads a `[[law]]` table, a deprecated kind as its new one.
pub(crate) fn read_law(mut table: toml::Table) -> Result<LawSpec, String> {
    if let Some(toml::Value::String(kind)) = table.get_mut("kind") {
        if let Some((_, new)) = DEPRECATED_KINDS.iter().find(|(old, _)| old == kind) {
            *kind = new.to_string();
        }
    }
    tagged_value(table)
}

/// The warnings of the `[[law]]` tables of `text` (a scenario file that parsed)
/// written with a deprecated kind. The parsed file no longer tells how a kind was
/// written, so the text is read again here; this goes with the deprecated names
/// in 0.2.
pub(crate) fn deprecation_warnings(text: &str) -> Vec<String> {
    let Ok(table) = toml::from_str::<toml::Table>(text) else {
        return Vec::new();
    };
    let Some(toml::Value::Array(laws)) = table.get("law") else {
        return Vec::new();
    };
    laws.iter()
        .enumerate()
        .filter_map(|(i, law)| {
            let kind = law.get("kind")?.as_str()?;
            let (old, new) = DEPRECATED_KINDS.iter().find(|(old, _)| *old == kind)?;
            Some(format!(
                "law[{i}]: kind = \"{old}\" is deprecated: write kind = \"{new}\" (read as \
                 `{new}` until 0.2)"
            ))
        })
        .collect()
}

/// A law to compare.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum LawSpec {
    /// No filter: `u = u_no`; written `kind = "unfiltered"` (`"nominal"` is read
    /// as it until 0.2, with a warning).
    Unfiltered {},
    /// Standard invariance control (SPEC 3).
    Standard {},
    /// The reconstruction of \[9\] (SPEC 5).
    Euler {
        /// `alpha_1`, default 0.25 (Table I).
        #[serde(default = "default_alpha_1")]
        alpha_1: f64,
        /// `alpha_2`, default 0.75 (Table I).
        #[serde(default = "default_alpha_2")]
        alpha_2: f64,
        /// `k`, default 50 (Table I).
        #[serde(default = "default_k")]
        k: f64,
    },
    /// The chattering-reduction law (SPEC 4).
    Novel {},
    /// A control-barrier-function QP baseline with exponential barrier conditions
    /// (the library's `CbfQpLaw`): the pole `-lambda` of every barrier condition.
    CbfQp {
        /// Pole location `lambda > 0`, rad/s; keep `lambda T_A` well below 1.
        lambda: f64,
        /// Keep one QP solver between samples (the library's `reusing_solver`);
        /// default false, a new solver per sample.
        #[serde(default)]
        reuse_solver: bool,
    },
    /// The project's smooth-braking law (SPEC 9): the smaller of the novel law's
    /// target and the barrier bound, combined by the inequality projection.
    Smooth {
        /// Pole location `lambda > 0` of the barrier bound, rad/s; default 20
        /// (the library's `DEFAULT_POLE`). `fitted_pole` in the library gives the
        /// pole that fits `gamma` and the relative degree (SPEC 9).
        lambda: Option<f64>,
    },
}

fn default_alpha_1() -> f64 {
    0.25
}
fn default_alpha_2() -> f64 {
    0.75
}
fn default_k() -> f64 {
    50.0
}

impl LawSpec {
    /// The kinds, as written in `kind = "..."`.
    pub const KINDS: &'static [&'static str] =
        &[UNFILTERED, "standard", "euler", "novel", "cbf_qp", "smooth"];

    /// One law of every kind with valid parameters, in the order of [`Self::KINDS`].
    pub fn examples() -> Vec<LawSpec> {
        vec![
            LawSpec::Unfiltered {},
            LawSpec::Standard {},
            LawSpec::Euler {
                alpha_1: default_alpha_1(),
                alpha_2: default_alpha_2(),
                k: default_k(),
            },
            LawSpec::Novel {},
            LawSpec::CbfQp {
                lambda: 20.0,
                reuse_solver: false,
            },
            LawSpec::Smooth { lambda: None },
        ]
    }

    /// The law's name in scenario files, reports and file names: the built law's
    /// [`CorrectiveLaw::name`], [`UNFILTERED`] without a filter.
    pub fn name(&self) -> &'static str {
        match self {
            LawSpec::Unfiltered {} => UNFILTERED,
            LawSpec::Standard {} => "standard",
            LawSpec::Euler { .. } => "euler",
            LawSpec::Novel {} => "novel",
            LawSpec::CbfQp { .. } => "cbf_qp",
            LawSpec::Smooth { .. } => "smooth",
        }
    }

    /// The corrective law, or `None` for the unfiltered run.
    ///
    /// # Errors
    /// The library's parameter checks.
    pub fn build(&self) -> Result<Option<Box<dyn CorrectiveLaw>>, SimError> {
        Ok(match *self {
            LawSpec::Unfiltered {} => None,
            LawSpec::Standard {} => Some(Box::new(StandardLaw::new())),
            LawSpec::Euler {
                alpha_1,
                alpha_2,
                k,
            } => Some(Box::new(EulerLookAheadLaw::with_parameters(
                alpha_1, alpha_2, k,
            )?)),
            LawSpec::Novel {} => Some(Box::new(ChatteringReductionLaw::new())),
            LawSpec::CbfQp {
                lambda,
                reuse_solver,
            } => {
                let law = CbfQpLaw::new(lambda)?;
                Some(Box::new(if reuse_solver {
                    law.reusing_solver()
                } else {
                    law
                }))
            }
            LawSpec::Smooth { lambda: None } => Some(Box::new(SmoothBrakingLaw::default())),
            LawSpec::Smooth {
                lambda: Some(lambda),
            } => Some(Box::new(SmoothBrakingLaw::new(lambda)?)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_has_an_example_whose_law_carries_the_kind_as_its_name() {
        let examples = LawSpec::examples();
        let names: Vec<&str> = examples.iter().map(LawSpec::name).collect();
        assert_eq!(names, LawSpec::KINDS);
        for spec in &examples {
            let built = spec.build().unwrap();
            let name = built.as_ref().map_or(UNFILTERED, |law| law.name());
            assert_eq!(name, spec.name());
            // The file's `kind` reads back as the same kind.
            let text = format!("kind = {:?}", spec.name());
            let table: toml::Table = toml::from_str(&text).unwrap();
            let parsed: Result<LawSpec, _> = tagged_value(table);
            if let Ok(parsed) = parsed {
                assert_eq!(parsed.name(), spec.name());
            } else {
                // Kinds with a required parameter say which one is missing, not
                // that the kind is unknown.
                assert!(parsed.unwrap_err().contains("missing field"));
            }
        }
    }
}
