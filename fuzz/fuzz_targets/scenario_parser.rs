//! Fuzz target: the scenario file parser of `invariance-sim` fed arbitrary text.
//!
//! The contract under test (`Scenario::from_toml`): any text gives a checked
//! scenario or a `ScenarioError` naming the file, the field and the value; never a
//! panic. A scenario that passes must also build every controller and monitor it
//! names, since `from_toml` promises that checking finds what running would.

#![no_main]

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
        assert!(
            scenario.constraint_model(&variant).is_ok(),
            "a checked scenario's variant `{}` does not build",
            variant.name
        );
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
