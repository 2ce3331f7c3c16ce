//! The laws by name: the one list that scenario files, the command line and the
//! bindings read, so that a law added here appears in all of them.
//!
//! Every law file declares one [`LawEntry`] (its name, a one-line summary, its
//! parameters and how to build it from them) and [`LAWS`] lists them, one line per
//! law. [`build_law`] checks the arguments against the entry (unknown names,
//! missing required parameters, a list where a number is wanted) before the law's
//! own constructor checks the values.

use super::{cbf_qp, euler, novel, smooth, standard, CorrectiveLaw};
use crate::error::Error;

/// A law chosen at run time.
pub type DynLaw = Box<dyn CorrectiveLaw + Sync>;

/// Every law that can be asked for by name, one line each.
pub static LAWS: &[LawEntry] = &[
    standard::ENTRY,
    euler::ENTRY,
    novel::ENTRY,
    cbf_qp::ENTRY,
    smooth::ENTRY,
];

/// What kind of value a parameter takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParameterKind {
    /// One number.
    Number,
    /// One number for every constraint, or one list with a number per constraint.
    PerConstraint,
    /// True or false.
    Flag,
}

/// A value given for a parameter.
#[derive(Clone, Debug, PartialEq)]
pub enum ParameterValue {
    /// One number.
    Number(f64),
    /// A number per constraint.
    Numbers(Vec<f64>),
    /// True or false.
    Flag(bool),
}

/// One parameter of a law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawParameter {
    /// Its name in scenario files and bindings.
    pub name: &'static str,
    /// The kind of value it takes.
    pub kind: ParameterKind,
    /// Whether it must be given.
    pub required: bool,
    /// What it is, with its unit and default.
    pub doc: &'static str,
}

/// A law as the registry knows it.
#[derive(Clone, Copy)]
pub struct LawEntry {
    /// Its name, as [`CorrectiveLaw::name`] of the law it builds.
    pub name: &'static str,
    /// One line on what it does, with its SPEC section.
    pub summary: &'static str,
    /// Its parameters.
    pub parameters: &'static [LawParameter],
    build: fn(&LawArguments<'_>) -> Result<DynLaw, Error>,
}

impl std::fmt::Debug for LawEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LawEntry")
            .field("name", &self.name)
            .field("parameters", &self.parameters)
            .finish_non_exhaustive()
    }
}

impl LawEntry {
    /// An entry; `build` receives arguments already checked against `parameters`.
    pub const fn new(
        name: &'static str,
        summary: &'static str,
        parameters: &'static [LawParameter],
        build: fn(&LawArguments<'_>) -> Result<DynLaw, Error>,
    ) -> Self {
        Self {
            name,
            summary,
            parameters,
            build,
        }
    }

    /// Builds the law from named arguments.
    ///
    /// # Errors
    /// [`Error::InvalidLaw`] for an unknown or missing parameter or a value of the
    /// wrong kind; the law's own errors for values out of range.
    pub fn build(&self, arguments: &[(&str, ParameterValue)]) -> Result<DynLaw, Error> {
        let arguments = LawArguments::check(self, arguments)?;
        (self.build)(&arguments)
    }
}

/// The arguments of one law, checked against its entry.
#[derive(Debug)]
pub struct LawArguments<'a> {
    entry: &'a LawEntry,
    given: &'a [(&'a str, ParameterValue)],
}

impl<'a> LawArguments<'a> {
    fn check(entry: &'a LawEntry, given: &'a [(&'a str, ParameterValue)]) -> Result<Self, Error> {
        let invalid = |reason: String| Error::InvalidLaw {
            law: entry.name.to_string(),
            reason,
        };
        for (index, (name, value)) in given.iter().enumerate() {
            if given[..index].iter().any(|(earlier, _)| earlier == name) {
                return Err(invalid(format!("parameter {name} is given twice")));
            }
            let Some(parameter) = entry.parameters.iter().find(|p| p.name == *name) else {
                return Err(invalid(format!(
                    "unknown parameter {name}; {}",
                    known_parameters(entry)
                )));
            };
            let fits = matches!(
                (parameter.kind, value),
                (ParameterKind::Number, ParameterValue::Number(_))
                    | (ParameterKind::PerConstraint, ParameterValue::Number(_))
                    | (ParameterKind::PerConstraint, ParameterValue::Numbers(_))
                    | (ParameterKind::Flag, ParameterValue::Flag(_))
            );
            if !fits {
                let wanted = match parameter.kind {
                    ParameterKind::Number => "a number",
                    ParameterKind::PerConstraint => "a number or one number per constraint",
                    ParameterKind::Flag => "true or false",
                };
                return Err(invalid(format!("parameter {name} takes {wanted}")));
            }
        }
        if let Some(missing) = entry
            .parameters
            .iter()
            .find(|p| p.required && !given.iter().any(|(name, _)| *name == p.name))
        {
            return Err(invalid(format!(
                "parameter {} is required ({})",
                missing.name, missing.doc
            )));
        }
        Ok(Self { entry, given })
    }

    fn value(&self, name: &str) -> Option<&ParameterValue> {
        self.given
            .iter()
            .find_map(|(given, value)| (*given == name).then_some(value))
    }

    /// The number given for `name`, if any.
    pub fn number(&self, name: &str) -> Option<f64> {
        match self.value(name)? {
            ParameterValue::Number(v) => Some(*v),
            _ => None,
        }
    }

    /// The numbers given for `name`: one, or one per constraint.
    pub fn numbers(&self, name: &str) -> Option<&[f64]> {
        match self.value(name)? {
            ParameterValue::Number(v) => Some(std::slice::from_ref(v)),
            ParameterValue::Numbers(v) => Some(v),
            ParameterValue::Flag(_) => None,
        }
    }

    /// The flag given for `name`, false if absent.
    pub fn flag(&self, name: &str) -> bool {
        matches!(self.value(name), Some(ParameterValue::Flag(true)))
    }

    /// The law's name.
    pub fn law(&self) -> &'static str {
        self.entry.name
    }
}

fn known_parameters(entry: &LawEntry) -> String {
    if entry.parameters.is_empty() {
        "the law takes none".to_string()
    } else {
        let names: Vec<&str> = entry.parameters.iter().map(|p| p.name).collect();
        format!("known: {}", names.join(", "))
    }
}

/// The entry of the law called `name`.
pub fn law_entry(name: &str) -> Option<&'static LawEntry> {
    LAWS.iter().find(|entry| entry.name == name)
}

/// The law called `name` with named arguments.
///
/// # Errors
/// [`Error::InvalidLaw`] for an unknown name (the message lists the known ones) or
/// arguments that do not fit the law; the law's own errors for values out of range.
pub fn build_law(name: &str, arguments: &[(&str, ParameterValue)]) -> Result<DynLaw, Error> {
    match law_entry(name) {
        Some(entry) => entry.build(arguments),
        None => {
            let known: Vec<&str> = LAWS.iter().map(|entry| entry.name).collect();
            Err(Error::InvalidLaw {
                law: name.to_string(),
                reason: format!("no law of that name; known: {}", known.join(", ")),
            })
        }
    }
}

/// A per-constraint parameter as a law constructor takes it: one value for every
/// constraint (`uniform`) or one per constraint (`per_constraint`).
pub(crate) fn per_constraint<T>(
    values: &[f64],
    uniform: impl FnOnce(f64) -> Result<T, Error>,
    per_constraint: impl FnOnce(&[f64]) -> Result<T, Error>,
) -> Result<T, Error> {
    match values {
        [one] => uniform(*one),
        many => per_constraint(many),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_entry_builds_a_law_of_its_own_name_with_its_required_parameters() {
        for entry in LAWS {
            let arguments: Vec<(&str, ParameterValue)> = entry
                .parameters
                .iter()
                .filter(|p| p.required)
                .map(|p| {
                    let value = match p.kind {
                        ParameterKind::Flag => ParameterValue::Flag(false),
                        _ => ParameterValue::Number(20.0),
                    };
                    (p.name, value)
                })
                .collect();
            let law = entry.build(&arguments).unwrap();
            assert_eq!(law.name(), entry.name);
            assert!(!entry.summary.is_empty());
        }
        let mut names: Vec<&str> = LAWS.iter().map(|e| e.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), LAWS.len(), "names are unique");
    }

    #[test]
    fn bad_arguments_name_the_law_and_the_parameter() {
        let message = |r: Result<DynLaw, Error>| match r {
            Err(Error::InvalidLaw { law, reason }) => format!("{law}: {reason}"),
            Err(other) => panic!("{other:?}"),
            Ok(law) => panic!("built {}", law.name()),
        };
        assert_eq!(
            message(build_law("fast", &[])),
            "fast: no law of that name; known: standard, euler, novel, cbf_qp, smooth"
        );
        assert_eq!(
            message(build_law(
                "novel",
                &[("gamma", ParameterValue::Number(1.0))]
            )),
            "novel: unknown parameter gamma; the law takes none"
        );
        assert_eq!(
            message(build_law(
                "smooth",
                &[("lambda", ParameterValue::Flag(true))]
            )),
            "smooth: parameter lambda takes a number or one number per constraint"
        );
        assert_eq!(
            message(build_law(
                "euler",
                &[("k", ParameterValue::Numbers(vec![1.0, 2.0]))]
            )),
            "euler: parameter k takes a number"
        );
        assert_eq!(
            message(build_law(
                "euler",
                &[
                    ("k", ParameterValue::Number(1.0)),
                    ("k", ParameterValue::Number(2.0))
                ]
            )),
            "euler: parameter k is given twice"
        );
        // Values out of range are the law's own errors.
        assert!(matches!(
            build_law("smooth", &[("lambda", ParameterValue::Number(-1.0))]),
            Err(Error::InvalidParameter { .. })
        ));
    }

    #[test]
    fn a_required_parameter_must_be_given() {
        const REQUIRED: LawEntry = LawEntry::new(
            "needs_k",
            "a test entry",
            &[LawParameter {
                name: "k",
                kind: ParameterKind::Number,
                required: true,
                doc: "a gain",
            }],
            |_| Ok(Box::new(super::super::novel::ChatteringReductionLaw::new())),
        );
        match REQUIRED.build(&[]) {
            Err(Error::InvalidLaw { law, reason }) => {
                assert_eq!(
                    (law.as_str(), reason.as_str()),
                    ("needs_k", "parameter k is required (a gain)")
                )
            }
            other => panic!("{:?}", other.map(|l| l.name())),
        }
        assert!(REQUIRED
            .build(&[("k", ParameterValue::Number(1.0))])
            .is_ok());
    }

    #[test]
    fn a_per_constraint_parameter_takes_one_value_or_a_list() {
        let one = build_law("smooth", &[("lambda", ParameterValue::Number(5.0))]).unwrap();
        let many = build_law(
            "smooth",
            &[("lambda", ParameterValue::Numbers(vec![5.0, 7.0]))],
        )
        .unwrap();
        assert_eq!((one.name(), many.name()), ("smooth", "smooth"));
    }
}
