//! The axes of a sweep: `KEY=V1,V2,...` on the command line, `KEY = [V1, V2,
//! ...]` in a `[sweep]` table.

use super::error::SweepError;

/// One axis of a sweep: a key path and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The key path (module docs).
    pub key: String,
    /// The values, in the order given.
    pub values: Vec<f64>,
}

impl Axis {
    /// Reads `KEY=V1,V2,...`.
    ///
    /// # Errors
    /// [`SweepError::Syntax`] without `=`, with an empty key or list, or with a
    /// value that is not a finite number.
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let syntax = |reason: String| SweepError::Syntax {
            text: text.to_string(),
            reason,
        };
        let (key, values) = text
            .split_once('=')
            .ok_or_else(|| syntax("expected KEY=V1,V2,...".into()))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(syntax("the key is empty".into()));
        }
        let values = values
            .split(',')
            .map(|v| {
                let v = v.trim();
                match v.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    Ok(_) => Err(syntax(format!("value `{v}` is not finite"))),
                    Err(_) => Err(syntax(format!("value `{v}` is not a number"))),
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            key: key.to_string(),
            values,
        })
    }
}

/// The axes of a `[sweep]` table; nested tables (TOML's dotted keys
/// `law.cbf_qp.lambda = [...]`) join their keys with `.`.
pub(super) fn table_axes(
    table: &toml::Table,
    prefix: &str,
    out: &mut Vec<Axis>,
) -> Result<(), String> {
    for (key, value) in table {
        let key = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            toml::Value::Table(inner) => table_axes(inner, &key, out)?,
            toml::Value::Array(items) => {
                let values = items
                    .iter()
                    .map(|v| match v {
                        toml::Value::Float(f) if f.is_finite() => Ok(*f),
                        toml::Value::Integer(i) => Ok(*i as f64),
                        other => Err(format!(
                            "[sweep] `{key}`: values must be finite numbers, got {other}"
                        )),
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                out.push(Axis { key, values });
            }
            other => {
                return Err(format!(
                    "[sweep] `{key}` must be an array of numbers, got {other}"
                ))
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_parse_and_reject_what_is_not_a_list_of_numbers() {
        let a = Axis::parse("law.cbf_qp.lambda = 20, 2e2 ,2000").unwrap();
        assert_eq!(a.key, "law.cbf_qp.lambda");
        assert_eq!(a.values, vec![20.0, 200.0, 2000.0]);
        for bad in [
            "gamma",
            "=1",
            "gamma=",
            "gamma=1,x",
            "gamma=inf",
            "gamma=1,,2",
        ] {
            assert!(
                matches!(Axis::parse(bad), Err(SweepError::Syntax { .. })),
                "{bad}"
            );
        }
    }
}
