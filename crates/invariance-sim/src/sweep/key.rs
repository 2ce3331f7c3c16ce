//! Key paths into the file as written (the module docs of [`super`]) and the
//! writing of a value at one.

use super::SWEEP_TABLE;
use crate::scenario::check::short;

/// One step of a key path.
#[derive(Clone, Debug, PartialEq)]
enum Segment {
    Name(String),
    Index(usize),
    Every,
}

fn segments(key: &str) -> Result<Vec<Segment>, String> {
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        match name {
            "" if rest.is_empty() || out.is_empty() => {
                return Err("empty segment (write a.b, a[0].b)".into())
            }
            "" => {}
            "*" => out.push(Segment::Every),
            _ => out.push(Segment::Name(name.to_string())),
        }
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .ok_or_else(|| format!("`{part}`: `[` without `]`"))?;
            let inner = &rest[1..close];
            if inner == "*" {
                out.push(Segment::Every);
            } else {
                let index = inner
                    .parse::<usize>()
                    .map_err(|_| format!("`[{inner}]` is not an index (0, 1, ...) or `*`"))?;
                out.push(Segment::Index(index));
            }
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return Err(format!("`{part}`: text after `]`"));
            }
        }
    }
    Ok(out)
}

fn type_name(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

/// The largest whole number a sweep writes as an integer: every integer up to it
/// is an exact `f64`.
const MAX_WHOLE: f64 = 9.0e15;

/// The number `x` in place of `slot`, keeping an integer field an integer. An
/// array is refused: a single value would set every entry without saying so
/// (`KEY[i]` sets one, `KEY[*]` every one).
fn set_number(slot: &mut toml::Value, x: f64, at: &str) -> Result<(), String> {
    match slot {
        toml::Value::Float(f) => *f = x,
        toml::Value::Integer(i) => {
            if x.fract() != 0.0 || x.abs() > MAX_WHOLE {
                return Err(format!(
                    "`{at}` is an integer field; {} is not a whole number",
                    short(x)
                ));
            }
            *i = x as i64;
        }
        toml::Value::Array(items) => {
            return Err(format!(
                "`{at}` is an array of {} entries: set one, `{at}[0]`, or every one, `{at}[*]`",
                items.len()
            ))
        }
        other => return Err(format!("`{at}` is {}, not a number", type_name(other))),
    }
    Ok(())
}

/// A field the file does not write, as the sweep adds it: a whole number as an
/// integer (which an integer field needs and a float field reads as well), any
/// other as a float.
fn new_number(x: f64) -> toml::Value {
    if x.fract() == 0.0 && x.abs() <= MAX_WHOLE {
        toml::Value::Integer(x as i64)
    } else {
        toml::Value::Float(x)
    }
}

fn label(table: &toml::Table) -> Option<&str> {
    ["kind", "name"]
        .iter()
        .find_map(|k| table.get(*k).and_then(toml::Value::as_str))
}

/// Sets `x` at `path` under `value` (`at` is the path walked so far); with
/// `strict`, a missing last field is an error instead of being added (under `*`).
/// Returns how many fields were set.
fn set_path(
    value: &mut toml::Value,
    path: &[Segment],
    x: f64,
    at: &str,
    strict: bool,
) -> Result<usize, String> {
    let Some((first, rest)) = path.split_first() else {
        set_number(value, x, at)?;
        return Ok(1);
    };
    let join = |s: &str| {
        if at.is_empty() {
            s.to_string()
        } else {
            format!("{at}.{s}")
        }
    };
    match (first, value) {
        (Segment::Name(name), toml::Value::Table(table)) => {
            let here = join(name);
            match table.get_mut(name) {
                Some(child) => set_path(child, rest, x, &here, strict),
                None if rest.is_empty() && !strict => {
                    table.insert(name.clone(), new_number(x));
                    Ok(1)
                }
                None => {
                    let fields: Vec<&str> = table.keys().map(String::as_str).collect();
                    Err(format!(
                        "no field `{name}` in {} (it has: {})",
                        if at.is_empty() { "the file" } else { at },
                        fields.join(", ")
                    ))
                }
            }
        }
        (Segment::Name(name), toml::Value::Array(items)) => {
            let labels: Vec<&str> = items
                .iter()
                .map(|i| i.as_table().and_then(label).unwrap_or("?"))
                .collect();
            let hits: Vec<usize> = (0..items.len())
                .filter(|&j| labels.get(j) == Some(&name.as_str()))
                .collect();
            match hits.as_slice() {
                [j] => {
                    let j = *j;
                    let here = format!("{at}[{j}]");
                    match items.get_mut(j) {
                        Some(item) => set_path(item, rest, x, &here, strict),
                        None => Err(format!("`{at}` has no entry {j}")),
                    }
                }
                [] => Err(format!(
                    "no entry of `{at}` has the kind or name `{name}` (they are: {})",
                    labels.join(", ")
                )),
                several => Err(format!(
                    "{} entries of `{at}` have the kind or name `{name}`; select one by index, `{at}[{}]`",
                    several.len(),
                    several.first().copied().unwrap_or(0)
                )),
            }
        }
        (Segment::Index(j), toml::Value::Array(items)) => {
            let len = items.len();
            let here = format!("{at}[{j}]");
            match items.get_mut(*j) {
                Some(item) => set_path(item, rest, x, &here, strict),
                None => Err(format!(
                    "index {j} is out of range: `{at}` has {len} entries (0 to {})",
                    len.saturating_sub(1)
                )),
            }
        }
        (Segment::Every, toml::Value::Array(items)) => {
            let mut count = 0;
            for (j, item) in items.iter_mut().enumerate() {
                // An entry without the rest of the path is skipped, not an error.
                if let Ok(n) = set_path(item, rest, x, &format!("{at}[{j}]"), true) {
                    count += n;
                }
            }
            if count == 0 {
                Err(format!("no entry of `{at}` has the rest of the path"))
            } else {
                Ok(count)
            }
        }
        (Segment::Index(j), other) => Err(format!(
            "`{at}` is {}, not an array, so `[{j}]` selects nothing",
            type_name(other)
        )),
        (Segment::Every, other) => Err(format!(
            "`{at}` is {}, not an array, so `*` selects nothing",
            type_name(other)
        )),
        (Segment::Name(name), other) => Err(format!(
            "`{at}` is {}, so `.{name}` selects nothing",
            type_name(other)
        )),
    }
}

/// Writes `x` at the key path `key` of the parsed file `file`.
///
/// # Errors
/// The reason, for a key that does not lead to a number (module docs).
pub fn set_key(file: &mut toml::Value, key: &str, x: f64) -> Result<(), String> {
    let path = segments(key)?;
    if path.is_empty() {
        return Err("the key is empty".into());
    }
    if path.first() == Some(&Segment::Name(SWEEP_TABLE.into())) {
        return Err("the [sweep] table itself cannot be swept".into());
    }
    set_path(file, &path, x, "", false).map(|_| ())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file() -> toml::Value {
        toml::Value::Table(
            toml::from_str(
                r#"
                sampling_interval = 0.001
                inter_sample_points = 10
                name = "x"
                [plant]
                mass = [15.0, 15.0]
                [[constraint]]
                kind = "plane"
                offset = -0.7
                [[constraint]]
                kind = "plane"
                offset = 0.5
                [[variant]]
                name = "h1"
                [[variant.constraint]]
                kind = "plane"
                offset = -1.0
                [[law]]
                kind = "cbf_qp"
                lambda = 20.0
                [[law]]
                kind = "smooth"
                lambda = 20.0
                [[law]]
                kind = "novel"
                "#,
            )
            .unwrap(),
        )
    }

    fn get(v: &toml::Value, key: &str) -> f64 {
        let text = toml::to_string(v).unwrap();
        let t: toml::Table = toml::from_str(&text).unwrap();
        let mut cur = toml::Value::Table(t);
        for seg in segments(key).unwrap() {
            cur = match seg {
                Segment::Name(n) => cur.get(&n).unwrap().clone(),
                Segment::Index(i) => cur.get(i).unwrap().clone(),
                Segment::Every => unreachable!(),
            };
        }
        cur.as_float()
            .unwrap_or_else(|| cur.as_integer().unwrap() as f64)
    }

    #[test]
    fn key_paths_reach_fields_entries_and_tables_by_kind_or_name() {
        let mut f = file();
        set_key(&mut f, "sampling_interval", 0.002).unwrap();
        set_key(&mut f, "plant.mass[1]", 3.0).unwrap();
        set_key(&mut f, "constraint[1].offset", 0.25).unwrap();
        set_key(&mut f, "law.cbf_qp.lambda", 200.0).unwrap();
        set_key(&mut f, "law[1].lambda", 300.0).unwrap();
        set_key(&mut f, "variant.h1.constraint[0].offset", -0.9).unwrap();
        set_key(&mut f, "inter_sample_points", 20.0).unwrap();
        assert_eq!(get(&f, "sampling_interval"), 0.002);
        assert_eq!(get(&f, "plant.mass[0]"), 15.0);
        assert_eq!(get(&f, "plant.mass[1]"), 3.0);
        assert_eq!(get(&f, "constraint[1].offset"), 0.25);
        assert_eq!(get(&f, "law[0].lambda"), 200.0);
        assert_eq!(get(&f, "law[1].lambda"), 300.0);
        assert_eq!(get(&f, "variant[0].constraint[0].offset"), -0.9);
        assert_eq!(f.get("inter_sample_points").unwrap().as_integer(), Some(20));
        // Every entry of an array, and every law that has the field.
        set_key(&mut f, "plant.mass[*]", 7.0).unwrap();
        assert_eq!(
            (get(&f, "plant.mass[0]"), get(&f, "plant.mass[1]")),
            (7.0, 7.0)
        );
        set_key(&mut f, "plant.mass.*", 8.0).unwrap();
        assert_eq!(
            (get(&f, "plant.mass[0]"), get(&f, "plant.mass[1]")),
            (8.0, 8.0)
        );
        set_key(&mut f, "law.*.lambda", 5.0).unwrap();
        assert_eq!(
            (get(&f, "law[0].lambda"), get(&f, "law[1].lambda")),
            (5.0, 5.0)
        );
        assert!(f
            .get("law")
            .unwrap()
            .get(2)
            .unwrap()
            .get("lambda")
            .is_none());
        // A missing last field is added (optional fields); the schema judges it.
        // A whole number goes in as an integer, which an integer field needs and
        // a float field reads as well.
        set_key(&mut f, "gamma", -9.0).unwrap();
        assert_eq!(get(&f, "gamma"), -9.0);
        assert_eq!(f.get("gamma").unwrap().as_integer(), Some(-9));
        set_key(&mut f, "constraint[0].gamma", -4.5).unwrap();
        assert_eq!(
            f.get("constraint")
                .unwrap()
                .get(0)
                .unwrap()
                .get("gamma")
                .unwrap()
                .as_float(),
            Some(-4.5)
        );
    }

    #[test]
    fn wrong_key_paths_say_what_is_there() {
        let cases = [
            ("plnt.mass", "no field `plnt` in the file"),
            (
                "plant.mass[2]",
                "index 2 is out of range: `plant.mass` has 2 entries",
            ),
            (
                "constraint[5].offset",
                "index 5 is out of range: `constraint` has 2 entries",
            ),
            ("name", "`name` is a string, not a number"),
            (
                "law.euler.k",
                "no entry of `law` has the kind or name `euler`",
            ),
            (
                "constraint.plane.offset",
                "2 entries of `constraint` have the kind or name `plane`",
            ),
            ("inter_sample_points", "integer field"),
            ("sampling_interval[0]", "not an array"),
            ("law.*.alpha", "no entry of `law` has the rest of the path"),
            ("plant..mass", "empty segment"),
            ("plant.mass[x]", "not an index"),
            (
                "plant.mass",
                "`plant.mass` is an array of 2 entries: set one, `plant.mass[0]`, or every one, `plant.mass[*]`",
            ),
            ("sweep.gamma", "cannot be swept"),
        ];
        for (key, expected) in cases {
            let x = if key == "inter_sample_points" {
                10.5
            } else {
                1.0
            };
            let e = set_key(&mut file(), key, x).unwrap_err();
            assert!(e.contains(expected), "{key}: {e}");
        }
    }
}
