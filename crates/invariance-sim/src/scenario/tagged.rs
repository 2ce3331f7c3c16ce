//! Reading tables with a `kind` (`{ kind = "name", fields... }`) as the variant
//! `name` of an enum, with the field names kept in every error. A leaf.

use serde::de::{DeserializeOwned, Error as _};
use serde::{Deserialize, Deserializer};

/// Reads a table `{ kind = "name", fields... }` as the variant `name` of `T`.
///
/// Serde's internally tagged enums buffer the table and lose the field names in
/// type errors; re-reading the table as the externally tagged `{ name = {...} }`
/// keeps them ("invalid type: ..., expected f64 in `radius`").
pub(crate) fn tagged_value<T: DeserializeOwned>(mut table: toml::Table) -> Result<T, String> {
    let kind = match table.remove("kind") {
        Some(toml::Value::String(kind)) => kind,
        Some(other) => return Err(format!("`kind` must be a string, got {other}")),
        None => return Err("missing field `kind`".to_string()),
    };
    let mut wrapper = toml::Table::new();
    wrapper.insert(kind, toml::Value::Table(table));
    toml::Value::Table(wrapper)
        .try_into()
        .map_err(|e: toml::de::Error| one_line(&e))
}

/// A parser message on one line.
pub(crate) fn one_line(e: &toml::de::Error) -> String {
    e.to_string().trim_end().replace('\n', " ")
}

/// `deserialize_with` for a field holding one table with a `kind`.
pub(crate) fn tagged<'de, D: Deserializer<'de>, T: DeserializeOwned>(d: D) -> Result<T, D::Error> {
    tagged_value(toml::Table::deserialize(d)?).map_err(D::Error::custom)
}

/// `deserialize_with` for an optional field holding one table with a `kind`.
pub(crate) fn tagged_option<'de, D: Deserializer<'de>, T: DeserializeOwned>(
    d: D,
) -> Result<Option<T>, D::Error> {
    tagged(d).map(Some)
}

/// An array of tables, each read by `read`; an error names the entry,
/// `what[i]`.
pub(crate) fn tagged_items<'de, D: Deserializer<'de>, T>(
    d: D,
    what: &str,
    read: impl Fn(toml::Table) -> Result<T, String>,
) -> Result<Vec<T>, D::Error> {
    Vec::<toml::Table>::deserialize(d)?
        .into_iter()
        .enumerate()
        .map(|(i, table)| read(table).map_err(|e| D::Error::custom(format!("{what}[{i}]: {e}"))))
        .collect()
}
