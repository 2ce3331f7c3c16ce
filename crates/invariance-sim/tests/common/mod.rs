//! What the behaviour tests of the shipped scenarios share.

use invariance_sim::Scenario;

/// The directory of the shipped scenario files.
pub const SCENARIOS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");

/// The text of the shipped scenario `name`.
pub fn shipped(name: &str) -> String {
    std::fs::read_to_string(format!("{SCENARIOS}/{name}")).unwrap()
}

/// The scenario `text` (read from the shipped file `name`, whose directory
/// resolves its paths) with `end_time` replaced (the test-only override that
/// keeps the suite short) and only the laws `laws` (`cbf_qp` with `lambda = 20`).
pub fn shortened_text(name: &str, text: String, end_time: &str, laws: &[&str]) -> Scenario {
    let mut text = text
        .lines()
        .map(|l| {
            if l.starts_with("end_time") {
                format!("end_time = {end_time}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let at = text.find("[[law]]").unwrap();
    text.truncate(at);
    for law in laws {
        text.push_str(&format!("[[law]]\nkind = \"{law}\"\n"));
        if *law == "cbf_qp" {
            text.push_str("lambda = 20.0\n");
        }
    }
    Scenario::from_toml(&text, format!("{SCENARIOS}/{name}")).unwrap_or_else(|e| panic!("{e}"))
}

/// [`shortened_text`] of the shipped file `name` as it is.
pub fn shortened(name: &str, end_time: &str, laws: &[&str]) -> Scenario {
    shortened_text(name, shipped(name), end_time, laws)
}
