//! The laws a scenario compares: the unfiltered run and every law of the
//! library's registry, by name. A law added to the registry is a kind of scenario
//! files without an edit here.

use super::true_plant::ModelErrorSpec;
use crate::error::SimError;
use invariance_control::laws::registry::LAWS;
use invariance_control::{build_law, DynLaw, ParameterKind, ParameterValue};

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
    let robust = read_robust_options(&mut table)?;
    let mut spec = law_from_table(table)?;
    if (robust.0.is_some() || robust.1) && spec.kind == UNFILTERED {
        return Err(format!(
            "the {UNFILTERED} run takes no `model_error` or `actuation_delay` (it has no filter)"
        ));
    }
    (spec.model_error, spec.actuation_delay) = robust;
    Ok(spec)
}

/// The keys of a law table that are the filter's, not the law's (SPEC 14), taken
/// out before the registry reads the others: `model_error = { ... }` and
/// `actuation_delay = true`.
fn read_robust_options(table: &mut toml::Table) -> Result<(Option<ModelErrorSpec>, bool), String> {
    let model_error = match table.remove("model_error") {
        Some(value) => Some(
            value
                .try_into::<ModelErrorSpec>()
                .map_err(|e| format!("`model_error`: {}", e.to_string().trim_end()))?,
        ),
        None => None,
    };
    let delay = match table.remove("actuation_delay") {
        Some(toml::Value::Boolean(flag)) => flag,
        Some(other) => {
            return Err(format!(
                "`actuation_delay` must be true or false, got {other}"
            ))
        }
        None => false,
    };
    Ok((model_error, delay))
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

/// A law to compare: `kind` names the unfiltered run or a law of the library's
/// registry (`invariance_control::laws::registry::LAWS`, so a law added there is
/// a kind here without an edit), the optional `name` labels the run (two runs of
/// one kind with other parameters, `name = "novel-robust"`), and every other key
/// is a parameter of the law: a number, a list of numbers (one per constraint) or
/// `true`/`false`, checked by the registry.
#[derive(Clone, PartialEq)]
pub struct LawSpec {
    kind: String,
    name: Option<String>,
    arguments: Vec<(String, ParameterValue)>,
    /// The model error the filter declares (SPEC 14.1).
    model_error: Option<ModelErrorSpec>,
    /// The filter predicts through one sample of actuation delay (SPEC 14.3).
    actuation_delay: bool,
}

impl LawSpec {
    /// The unfiltered run.
    pub fn unfiltered() -> Self {
        Self::of(UNFILTERED)
    }

    /// The law `kind` with its default parameters.
    pub fn of(kind: &str) -> Self {
        Self {
            kind: kind.to_string(),
            name: None,
            arguments: Vec::new(),
            model_error: None,
            actuation_delay: false,
        }
    }

    /// The law `kind` with `arguments`.
    pub fn with_arguments(kind: &str, arguments: Vec<(String, ParameterValue)>) -> Self {
        Self {
            arguments,
            ..Self::of(kind)
        }
    }

    /// This law under the label `name`.
    pub fn named(mut self, name: &str) -> Self {
        self.name = Some(name.to_string());
        self
    }

    /// This law on a filter that declares the model error `spec` (SPEC 14.1).
    pub fn with_model_error(mut self, spec: ModelErrorSpec) -> Self {
        self.model_error = Some(spec);
        self
    }

    /// This law on a filter that predicts through one sample of actuation delay
    /// (SPEC 14.3) on the variants whose true plant has that delay
    /// (`true_plant.actuation_delay`); on the others the filter is prompt.
    pub fn with_actuation_delay(mut self) -> Self {
        self.actuation_delay = true;
        self
    }

    /// The model error the filter declares, if any.
    pub fn model_error(&self) -> Option<&ModelErrorSpec> {
        self.model_error.as_ref()
    }

    /// Whether the filter predicts through the plant's actuation delay, where
    /// the plant has one.
    pub fn actuation_delay(&self) -> bool {
        self.actuation_delay
    }

    /// The kinds, as written in `kind = "..."`: the unfiltered run and every law
    /// of the library's registry.
    pub fn kinds() -> Vec<&'static str> {
        std::iter::once(UNFILTERED)
            .chain(LAWS.iter().map(|entry| entry.name))
            .collect()
    }

    /// One law of every kind with its required parameters, in the order of
    /// [`Self::kinds`].
    pub fn examples() -> Vec<LawSpec> {
        std::iter::once(Self::unfiltered())
            .chain(LAWS.iter().map(|entry| {
                let arguments = entry
                    .parameters
                    .iter()
                    .filter(|p| p.required)
                    .map(|p| {
                        let value = match p.kind {
                            ParameterKind::Flag => ParameterValue::Flag(false),
                            _ => ParameterValue::Number(20.0),
                        };
                        (p.name.to_string(), value)
                    })
                    .collect();
                Self::with_arguments(entry.name, arguments)
            }))
            .collect()
    }

    /// The kind.
    pub fn kind(&self) -> &str {
        &self.kind
    }

    /// The run's name in reports and file names: its label, else its kind (the
    /// built law's [`invariance_control::CorrectiveLaw::name`], [`UNFILTERED`]
    /// without a filter).
    pub fn name(&self) -> &str {
        self.name.as_deref().unwrap_or(&self.kind)
    }

    /// The parameters as written.
    pub fn arguments(&self) -> &[(String, ParameterValue)] {
        &self.arguments
    }

    /// The corrective law, or `None` for the unfiltered run.
    ///
    /// # Errors
    /// The registry's checks of the kind and the parameters, and the law's own.
    pub fn build(&self) -> Result<Option<DynLaw>, SimError> {
        if self.kind == UNFILTERED {
            if let Some((name, _)) = self.arguments.first() {
                return Err(SimError::Control(invariance_control::Error::InvalidLaw {
                    law: UNFILTERED.to_string(),
                    reason: format!("unknown parameter {name}; the unfiltered run takes none"),
                }));
            }
            return Ok(None);
        }
        let arguments: Vec<(&str, ParameterValue)> = self
            .arguments
            .iter()
            .map(|(name, value)| (name.as_str(), value.clone()))
            .collect();
        Ok(Some(build_law(&self.kind, &arguments)?))
    }
}

/// A law table's parameter value: a number, a list of numbers, or a flag.
fn parameter_value(key: &str, value: &toml::Value) -> Result<ParameterValue, String> {
    let number = |v: &toml::Value| match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    };
    match value {
        toml::Value::Boolean(flag) => Ok(ParameterValue::Flag(*flag)),
        toml::Value::Array(items) => items
            .iter()
            .map(&number)
            .collect::<Option<Vec<f64>>>()
            .map(ParameterValue::Numbers)
            .ok_or_else(|| format!("`{key}`: a list of a law's parameter holds numbers only")),
        other => number(other).map(ParameterValue::Number).ok_or_else(|| {
            format!(
                "`{key}` = {other}: a law's parameter is a number, a list of numbers or true/false"
            )
        }),
    }
}

/// A `[[law]]` table as a [`LawSpec`] (the kind and the shape of the values;
/// the registry checks the names and the ranges when the law is built).
fn law_from_table(mut table: toml::Table) -> Result<LawSpec, String> {
    let kind = match table.remove("kind") {
        Some(toml::Value::String(kind)) => kind,
        Some(other) => return Err(format!("`kind` must be a string, got {other}")),
        None => return Err("missing field `kind`".to_string()),
    };
    let kinds = LawSpec::kinds();
    if !kinds.contains(&kind.as_str()) {
        let expected: Vec<String> = kinds.iter().map(|k| format!("`{k}`")).collect();
        return Err(format!(
            "unknown law `{kind}`, expected one of {}",
            expected.join(", ")
        ));
    }
    let name = match table.remove("name") {
        Some(toml::Value::String(name)) => Some(name),
        Some(other) => return Err(format!("`name` must be a string, got {other}")),
        None => None,
    };
    let known: Vec<&str> = std::iter::once("name")
        .chain(
            invariance_control::law_entry(&kind)
                .map(|entry| entry.parameters)
                .unwrap_or(&[])
                .iter()
                .map(|p| p.name),
        )
        .collect();
    let mut arguments = Vec::with_capacity(table.len());
    for (key, value) in &table {
        if !known.contains(&key.as_str()) {
            let expected: Vec<String> = known.iter().map(|k| format!("`{k}`")).collect();
            return Err(format!(
                "unknown field `{key}` of law `{kind}`, expected one of {}",
                expected.join(", ")
            ));
        }
        arguments.push((key.clone(), parameter_value(key, value)?));
    }
    Ok(LawSpec {
        kind,
        name,
        arguments,
        model_error: None,
        actuation_delay: false,
    })
}

impl std::fmt::Debug for LawSpec {
    /// As written in a file: `{ kind = "smooth", lambda = 20.0 }`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Display::fmt(self, f)
    }
}

impl std::fmt::Display for LawSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{{ kind = {:?}", self.kind)?;
        if let Some(name) = &self.name {
            write!(f, ", name = {name:?}")?;
        }
        for (key, value) in &self.arguments {
            match value {
                ParameterValue::Number(v) => write!(f, ", {key} = {v:?}")?,
                ParameterValue::Numbers(v) => write!(f, ", {key} = {v:?}")?,
                ParameterValue::Flag(v) => write!(f, ", {key} = {v}")?,
            }
        }
        if let Some(spec) = &self.model_error {
            write!(f, ", model_error = {spec}")?;
        }
        if self.actuation_delay {
            write!(f, ", actuation_delay = true")?;
        }
        write!(f, " }}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_has_an_example_whose_law_carries_the_kind_as_its_name() {
        let examples = LawSpec::examples();
        let names: Vec<&str> = examples.iter().map(LawSpec::name).collect();
        assert_eq!(names, LawSpec::kinds());
        for spec in &examples {
            let built = spec.build().unwrap();
            let name = built.as_ref().map_or(UNFILTERED, |law| law.name());
            assert_eq!(name, spec.name());
            // The file's `kind` reads back as the same kind.
            let table: toml::Table = toml::from_str(&format!("kind = {:?}", spec.kind())).unwrap();
            assert_eq!(read_law(table).unwrap().kind(), spec.kind());
        }
    }

    #[test]
    fn a_law_table_reads_its_label_and_parameters() {
        let text = "kind = \"smooth\"\nname = \"smooth-fast\"\nlambda = [20, 30.5]";
        let spec = read_law(toml::from_str(text).unwrap()).unwrap();
        assert_eq!((spec.kind(), spec.name()), ("smooth", "smooth-fast"));
        assert_eq!(
            spec.arguments(),
            &[(
                "lambda".to_string(),
                ParameterValue::Numbers(vec![20.0, 30.5])
            )]
        );
        assert_eq!(spec.build().unwrap().unwrap().name(), "smooth");
        let bad = read_law(toml::from_str("kind = \"novle\"").unwrap()).unwrap_err();
        assert!(
            bad.starts_with("unknown law `novle`, expected one of `unfiltered`, `standard`"),
            "{bad}"
        );
        let text = read_law(toml::from_str("kind = \"euler\"\nk = \"x\"").unwrap()).unwrap_err();
        assert!(text.contains("`k`"), "{text}");
        let unknown =
            read_law(toml::from_str("kind = \"smooth\"\nlamda = 3").unwrap()).unwrap_err();
        assert_eq!(
            unknown,
            "unknown field `lamda` of law `smooth`, expected one of `name`, `lambda`"
        );
    }
}
