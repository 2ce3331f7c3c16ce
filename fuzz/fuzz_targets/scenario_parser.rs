//! Fuzz target: the scenario file parser of `invariance-sim` fed arbitrary text.
//!
//! The contract under test (`Scenario::from_toml`): any text gives a checked
//! scenario or a `ScenarioError` naming the file, the field and the value; never a
//! panic. A scenario that passes must also build every controller and monitor it
//! names, since `from_toml` promises that checking finds what running would, and
//! the kinds of its rows must match its constraint models.

#![no_main]

use invariance_control::ConstraintModel;
use invariance_sim::scenario::Scenario;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(scenario) = Scenario::from_toml(text, "fuzz.toml") else {
        return;
    };
    for variant in scenario.variants() {
        let model = scenario.constraint_model(&variant);
        assert!(
            model.is_ok(),
            "a checked scenario's variant `{}` does not build",
            variant.name
        );
        // The model built once with the scenario names the kind of each of its rows.
        let rows = model.map_or(0, |m| m.relative_degrees().len());
        assert_eq!(scenario.row_kinds(&variant).map(|k| k.len()).ok(), Some(rows));
        assert!(scenario.monitor(&variant).is_ok());
        for law in scenario.laws() {
            assert!(
                scenario.controller(&variant, law).is_ok(),
                "a checked scenario's law `{}` does not build",
                law.name()
            );
        }
    }
    assert!(scenario.simulation().is_ok());
});
