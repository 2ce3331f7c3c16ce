//! Scenario files: every mistake is rejected with a message naming the file, the
//! field and the value.

use invariance_control::ConstraintModel;
use invariance_sim::{Scenario, ScenarioError};

const VALID: &str = r#"
name = "wall"
sampling_interval = 0.001
end_time = 0.2
gamma = -18.0

[plant]
kind = "cartesian_robot"
mass = [15.0, 15.0]

[nominal]
kind = "impedance"
stiffness = [600.0, 600.0]
damping = [80.0, 80.0]

[reference]
kind = "constant"
position = [0.8, 0.3]

[[constraint]]
kind = "plane"
normal = [1.0, 0.0]
offset = -0.70

[[variant]]
name = "base"

[[law]]
kind = "novel"

[[law]]
kind = "euler"
"#;

fn error_of(text: &str) -> String {
    match Scenario::from_toml(text, "scenarios/broken.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn assert_mentions(message: &str, parts: &[&str]) {
    for part in parts {
        assert!(
            message.contains(part),
            "message does not mention {part:?}:\n{message}"
        );
    }
}

#[test]
fn the_valid_file_parses_with_the_papers_defaults() {
    let scenario = Scenario::from_toml(VALID, "wall.toml").unwrap();
    assert_eq!(scenario.variants()[0].planes[0].gamma, -18.0);
    assert_eq!(scenario.laws()[1], invariance_sim::LawSpec::of("euler"));
    let simulation = scenario.simulation().unwrap();
    assert_eq!(simulation.samples(), 200);
    assert_eq!(simulation.inter_sample_points, 10);
    // At rest at y_des(0).
    assert_eq!(simulation.initial_state, vec![0.8, 0.3, 0.0, 0.0]);
}

#[test]
fn a_typo_in_a_field_name_is_rejected_with_the_field_and_its_line() {
    let text = VALID.replace("sampling_interval", "sampling_intervall");
    let e = error_of(&text);
    assert_mentions(
        &e,
        &["scenarios/broken.toml", "sampling_intervall", "line 3"],
    );
    let text = VALID.replace("stiffness", "stifness");
    assert_mentions(&error_of(&text), &["broken.toml", "stifness"]);
}

#[test]
fn a_wrong_type_is_rejected_with_the_value() {
    let text = VALID.replace("end_time = 0.2", "end_time = \"soon\"");
    assert_mentions(&error_of(&text), &["broken.toml", "end_time", "soon"]);
    let text = VALID.replace("mass = [15.0, 15.0]", "mass = 15.0");
    assert_mentions(&error_of(&text), &["broken.toml", "mass"]);
}

#[test]
fn a_missing_field_is_named() {
    let text = VALID.replace("end_time = 0.2\n", "");
    assert_mentions(&error_of(&text), &["broken.toml", "end_time"]);
    let text = VALID.replace("offset = -0.70\n", "");
    assert_mentions(&error_of(&text), &["broken.toml", "offset"]);
}

#[test]
fn negative_times_are_rejected() {
    let text = VALID.replace("end_time = 0.2", "end_time = -1.0");
    let e = error_of(&text);
    assert_mentions(&e, &["broken.toml", "`end_time`", "-1.0", "> 0"]);
    let text = VALID.replace("sampling_interval = 0.001", "sampling_interval = -0.001");
    assert_mentions(&error_of(&text), &["`sampling_interval`", "-0.001"]);
    let text = VALID.replace("end_time = 0.2", "end_time = 0.2005");
    assert_mentions(&error_of(&text), &["`end_time`", "whole number"]);
    // A run that could not be held in memory is refused before it starts.
    let text = VALID.replace("end_time = 0.2", "end_time = 1e9");
    assert_mentions(
        &error_of(&text),
        &["`end_time`", "1000000000.0", "at most 10000000"],
    );
    let text = VALID.replace("gamma = -18.0", "gamma = -18.0\ninter_sample_points = 5");
    assert_mentions(
        &error_of(&text),
        &["`inter_sample_points`", "5", "at least 10"],
    );
}

#[test]
fn an_unknown_law_name_is_rejected() {
    let text = VALID.replace("kind = \"novel\"", "kind = \"noval\"");
    let e = error_of(&text);
    assert_mentions(&e, &["broken.toml", "noval", "novel", "standard"]);
}

#[test]
fn gamma_must_be_negative() {
    let text = VALID.replace("gamma = -18.0", "gamma = 0.0");
    assert_mentions(
        &error_of(&text),
        &["broken.toml", "`gamma`", "0.0", "<= -1e-12"],
    );
    // Below the magnitude the library supports (SPEC 6a): refused with the range.
    let text = VALID.replace("gamma = -18.0", "gamma = -1e-300");
    assert_mentions(&error_of(&text), &["`gamma`", "1e-300", "<= -1e-12"]);
    let text = VALID.replace("offset = -0.70", "offset = -0.70\ngamma = 3.0");
    assert_mentions(&error_of(&text), &["`constraint[0].gamma`", "3.0"]);
    let text = VALID.replace("gamma = -18.0\n", "");
    assert_mentions(&error_of(&text), &["`constraint[0].gamma`", "missing"]);
}

#[test]
fn vectors_of_the_wrong_length_are_rejected() {
    let text = VALID.replace("normal = [1.0, 0.0]", "normal = [1.0, 0.0, 0.0]");
    assert_mentions(
        &error_of(&text),
        &["`constraint[0].normal`", "[1.0, 0.0, 0.0]", "2 entries"],
    );
    let text = VALID.replace("damping = [80.0, 80.0]", "damping = [80.0]");
    assert_mentions(&error_of(&text), &["`nominal.damping`", "[80.0]"]);
}

#[test]
fn balls_need_a_positive_radius_and_a_centre_per_axis() {
    let ball = VALID.replace(
        "kind = \"plane\"\nnormal = [1.0, 0.0]\noffset = -0.70",
        "kind = \"ball\"\ncentre = [0.6, 0.3]\nradius = 0.5",
    );
    let scenario = Scenario::from_toml(&ball, "ball.toml").unwrap();
    assert!(!scenario.variants()[0].is_linear());
    let text = ball.replace("radius = 0.5", "radius = -0.5");
    assert_mentions(&error_of(&text), &["`constraint[0].radius`", "-0.5", "> 0"]);
    let text = ball.replace("centre = [0.6, 0.3]", "centre = [0.6]");
    assert_mentions(&error_of(&text), &["`constraint[0].centre`", "[0.6]"]);
}

#[test]
fn semantic_mistakes_in_laws_and_variants_are_named() {
    let text = VALID.replace("kind = \"euler\"", "kind = \"euler\"\nk = -5.0");
    assert_mentions(&error_of(&text), &["`law[1].k`", "-5.0"]);
    let text = VALID.replace("kind = \"euler\"", "kind = \"novel\"");
    assert_mentions(&error_of(&text), &["`law[1].kind`", "novel", "once"]);
    let text = VALID.replace("name = \"base\"", "name = \"a/b\"");
    assert_mentions(&error_of(&text), &["`variant[0].name`", "a/b"]);
    let text = VALID.replace("[[variant]]\nname = \"base\"\n", "");
    assert_mentions(&error_of(&text), &["`variant`"]);
}

#[test]
fn contradictory_planes_are_reported_with_the_variant() {
    // x1 <= 0.70 and x1 >= 0.80 admit no position.
    let text = VALID.replace(
        "name = \"base\"",
        "name = \"base\"\n[[variant.constraint]]\nkind = \"plane\"\nnormal = [-1.0, 0.0]\noffset = 0.80",
    );
    let e = Scenario::from_toml(&text, "broken.toml").unwrap_err();
    assert!(matches!(e, ScenarioError::Build { ref variant, .. } if variant == "base"));
    assert_mentions(&e.to_string(), &["broken.toml", "base", "empty"]);
}

#[test]
fn the_shipped_scenarios_are_valid() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            Scenario::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
            count += 1;
        }
    }
    assert!(count >= 1);
}

#[test]
fn a_denormal_mass_is_named_as_the_mass() {
    let text = VALID.replace("mass = [15.0, 15.0]", "mass = [15.0, 1e-320]");
    let e = error_of(&text);
    assert_mentions(
        &e,
        &["broken.toml", "`plant.mass`", "1e-320", "finite inverse"],
    );
    let damped = VALID.replace(
        "kind = \"cartesian_robot\"\nmass = [15.0, 15.0]",
        "kind = \"damped_robot\"\nmass = [1e-320, 15.0]\nviscous = [1.0, 1.0]\ncubic = [0.0, 0.0]\nsubsteps = 1",
    );
    assert_mentions(&error_of(&damped), &["`plant.mass`", "1e-320"]);
}

#[test]
fn a_denormal_sampling_interval_gives_a_short_message_naming_the_field() {
    for t_a in ["1e-320", "1e-310"] {
        let text = VALID.replace(
            "sampling_interval = 0.001",
            &format!("sampling_interval = {t_a}"),
        );
        let e = error_of(&text);
        assert_mentions(&e, &["`sampling_interval`", t_a]);
        assert!(e.len() < 200, "{} characters: {e}", e.len());
    }
    // A whole number of tiny intervals that is too many samples: no long number either.
    let text = VALID
        .replace("sampling_interval = 0.001", "sampling_interval = 1e-300")
        .replace("end_time = 0.2", "end_time = 1e-290");
    let e = error_of(&text);
    assert_mentions(&e, &["`end_time`", "at most 10000000"]);
    assert!(e.len() < 200, "{} characters: {e}", e.len());
}

#[test]
fn every_kind_is_documented_in_the_fuzz_dictionary_and_the_docs() {
    use invariance_sim::scenario::{ForceSpec, NominalSpec, PlantSpec, ReferenceSpec, Shape};
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let read = |path: &str| std::fs::read_to_string(format!("{root}/{path}")).unwrap();
    let dictionary = read("fuzz/scenario.dict");
    let results = read("docs/results.md");
    let law_kinds = invariance_sim::LawSpec::kinds();
    for (table, kinds) in [
        ("plant", PlantSpec::KINDS),
        ("nominal", NominalSpec::KINDS),
        ("external_force", ForceSpec::KINDS),
        ("reference", ReferenceSpec::KINDS),
        ("constraint", Shape::KINDS),
        ("law", &law_kinds[..]),
    ] {
        for kind in kinds {
            let quoted = format!("\"{kind}\"");
            assert!(
                dictionary.lines().any(|l| l == quoted),
                "fuzz/scenario.dict lacks {quoted}"
            );
            let code = format!("`{kind}`");
            assert!(
                results.contains(&code),
                "docs/results.md lacks {table} kind {code}"
            );
        }
    }
}

/// The names in backticks after "expected" in a parser message.
fn expected_names(message: &str) -> Vec<String> {
    let Some((_, list)) = message.split_once("expected") else {
        return Vec::new();
    };
    list.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// The parser's own lists of kinds and fields, harvested from its messages for an
/// unknown kind and an unknown field: the dictionary must hold every one, so a
/// kind or field added without its dictionary entry fails here.
#[test]
fn the_fuzz_dictionary_holds_every_kind_and_field_the_parser_knows() {
    use invariance_sim::scenario::{NominalSpec, PlantSpec, ReferenceSpec, Shape};
    let dictionary = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fuzz/scenario.dict"
    ))
    .unwrap();
    let in_dictionary = |name: &str| dictionary.lines().any(|l| l == format!("\"{name}\""));
    // (text to replace in VALID, the kinds of that table)
    let law_kinds = invariance_sim::LawSpec::kinds();
    let tables: [(&str, &[&str]); 5] = [
        ("kind = \"cartesian_robot\"", PlantSpec::KINDS),
        ("kind = \"impedance\"", NominalSpec::KINDS),
        ("kind = \"constant\"", ReferenceSpec::KINDS),
        ("kind = \"plane\"", Shape::KINDS),
        ("kind = \"novel\"", &law_kinds[..]),
    ];
    let mut names = Vec::new();
    for (at, kinds) in tables {
        let unknown = error_of(&VALID.replacen(at, "kind = \"no_such_kind\"", 1));
        let listed = expected_names(&unknown);
        assert_eq!(
            listed, kinds,
            "KINDS differs from the parser's list: {unknown}"
        );
        for kind in kinds {
            let text = VALID.replacen(at, &format!("kind = \"{kind}\"\nzzz_unknown = 1"), 1);
            let message = error_of(&text);
            assert!(message.contains("unknown field"), "{message}");
            names.push(kind.to_string());
            names.extend(expected_names(&message));
        }
    }
    // The top level and the variant table.
    names.extend(expected_names(&error_of(&format!(
        "zzz_unknown = 1\n{VALID}"
    ))));
    names.extend(expected_names(&error_of(
        &VALID.replace("name = \"base\"", "name = \"base\"\nzzz_unknown = 1"),
    )));
    for name in [
        "gamma",
        "zero",
        "constant",
        "piecewise_linear",
        "times",
        "forces",
        "force",
    ] {
        names.push(name.to_string());
    }
    let missing: Vec<&String> = names.iter().filter(|n| !in_dictionary(n)).collect();
    assert!(missing.is_empty(), "fuzz/scenario.dict lacks {missing:?}");
}

#[test]
fn integrator_chains_take_orders_one_to_four_and_one_gain_per_state() {
    let chain = VALID
        .replace(
            "kind = \"cartesian_robot\"\nmass = [15.0, 15.0]",
            "kind = \"integrator_chain\"\naxes = 2\norder = 3",
        )
        .replace(
            "kind = \"impedance\"\nstiffness = [600.0, 600.0]\ndamping = [80.0, 80.0]",
            "kind = \"state_feedback\"\ngains = [27.0, 27.0, 9.0]",
        );
    let scenario = Scenario::from_toml(&chain, "chain.toml").unwrap();
    // At rest at y_des(0): positions, then zeros for q' and q''.
    assert_eq!(
        scenario.simulation().unwrap().initial_state,
        vec![0.8, 0.3, 0.0, 0.0, 0.0, 0.0]
    );
    let text = chain.replace("order = 3", "order = 5");
    assert_mentions(&error_of(&text), &["`plant.order`", "5", "between 1 and 4"]);
    let text = chain.replace("axes = 2", "axes = 0");
    assert_mentions(&error_of(&text), &["`plant.axes`", "at least 1"]);
    let text = chain.replace("gains = [27.0, 27.0, 9.0]", "gains = [27.0, 27.0]");
    assert_mentions(&error_of(&text), &["`nominal.gains`", "3 finite entries"]);
    let text = chain.replace(
        "gamma = -18.0",
        "gamma = -18.0\ninitial_state = [0.0, 0.0, 0.0, 0.0]",
    );
    assert_mentions(&error_of(&text), &["`initial_state`", "6 entries"]);
}

/// `VALID` with `input_limits = <limits>` at the top of the file.
fn with_limits(limits: &str) -> String {
    VALID.replace(
        "gamma = -18.0\n",
        &format!("gamma = -18.0\ninput_limits = {limits}\n"),
    )
}

/// A moving wall (SPEC 11) on the valid file: `motion` after the plane's offset.
fn with_motion(motion: &str) -> String {
    VALID.replacen(
        "offset = -0.70\n",
        &format!("offset = -0.70\nmotion = {motion}\n"),
        1,
    )
}

#[test]
fn input_limits_of_the_wrong_length_are_rejected_with_the_side() {
    let e = error_of(&with_limits("{ lower = [-1.0], upper = [1.0, 1.0] }"));
    assert_mentions(
        &e,
        &[
            "scenarios/broken.toml",
            "`input_limits.lower`",
            "[-1.0]",
            "must have 2 entries",
        ],
    );
    let text = VALID.replace(
        "name = \"base\"\n",
        "name = \"base\"\ninput_limits = { lower = [-1.0, -1.0], upper = [1.0] }\n",
    );
    assert_mentions(
        &error_of(&text),
        &["`variant[0].input_limits.upper`", "must have 2 entries"],
    );
}

#[test]
fn input_limits_need_lower_at_most_upper_and_no_nan() {
    for (limits, input) in [
        ("{ lower = [-1.0, 2.0], upper = [1.0, 1.0] }", "input 1"),
        ("{ lower = [nan, -1.0], upper = [1.0, 1.0] }", "input 0"),
        ("{ lower = [-1.0, -1.0], upper = [nan, 1.0] }", "input 0"),
        ("{ lower = [inf, -1.0], upper = [inf, 1.0] }", "input 0"),
        ("{ lower = [-1.0, -inf], upper = [1.0, -inf] }", "input 1"),
    ] {
        let e = error_of(&with_limits(limits));
        assert_mentions(&e, &["`input_limits`", input, "need lower <= upper"]);
    }
}

#[test]
fn an_unknown_key_in_input_limits_is_rejected() {
    let e = error_of(&with_limits("{ lower = [-1.0, -1.0], uper = [1.0, 1.0] }"));
    assert_mentions(&e, &["unknown field `uper`", "expected `lower` or `upper`"]);
}

#[test]
fn input_limits_are_checked_for_braking_at_gamma_when_built() {
    // The wall x1 <= 0.70 with 15 kg at 18 m/s^2 needs 270 N; infinite sides
    // are no limit.
    let enough = Scenario::from_toml(
        &with_limits("{ lower = [-270.5, -inf], upper = [270.5, inf] }"),
        "s.toml",
    )
    .unwrap();
    assert!(enough.warnings().is_empty(), "{:?}", enough.warnings());
    assert!(enough.variants()[0].input_limits.is_some());
    let short = Scenario::from_toml(
        &with_limits("{ lower = [-200.0, -200.0], upper = [200.0, 200.0] }"),
        "s.toml",
    )
    .unwrap();
    let warnings = short.warnings().join("\n");
    assert_mentions(
        &warnings,
        &[
            "variant `base`: h1 alone cannot brake at gamma",
            "0.7407 times gamma (h1 -13.3333)",
            "gammas the box can give at every corner: h1 -13.3333",
        ],
    );
    // A variant's own limits replace the file's.
    let text = with_limits("{ lower = [-200.0, -200.0], upper = [200.0, 200.0] }").replace(
        "name = \"base\"\n",
        "name = \"base\"\ninput_limits = { lower = [-300.0, -300.0], upper = [300.0, 300.0] }\n",
    );
    let own = Scenario::from_toml(&text, "s.toml").unwrap();
    assert!(own.warnings().is_empty(), "{:?}", own.warnings());
    assert_eq!(
        own.variants()[0].input_limits.as_ref().unwrap().upper(),
        &[300.0, 300.0]
    );
}

#[test]
fn a_valid_motion_moves_the_plane() {
    let text = with_motion("{ knots = [0.0, 0.1], coefficients = [[0.0, 0.0, 1.0]] }");
    let scenario = Scenario::from_toml(&text, "wall.toml").unwrap();
    let variant = &scenario.variants()[0];
    assert!(variant.moves());
    let motion = variant.constraints[0].motion().unwrap();
    assert!((motion.value(0.05) - 0.0025).abs() < 1e-15);
    match variant.constraints[0].outline_at(0.05) {
        Some(invariance_sim::Outline::Line { c, .. }) => {
            assert!((c - (-0.70 + 0.0025)).abs() < 1e-15)
        }
        other => panic!("{other:?}"),
    }
    scenario.dry_run().unwrap();
}

#[test]
fn broken_motions_are_rejected_with_the_field() {
    for (motion, reason) in [
        (
            "{ knots = [0.0, 0.0], coefficients = [[1.0]] }",
            "strictly increasing",
        ),
        ("{ knots = [0.0], coefficients = [] }", "at least two knots"),
        (
            "{ knots = [0.0, 1.0, 2.0], coefficients = [[1.0]] }",
            "expected length 2, got 1",
        ),
        (
            "{ knots = [0.0, 1.0], coefficients = [[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]] }",
            "1 to MAX_MOTION_DEGREE + 1 = 8 coefficients",
        ),
        (
            "{ knots = [0.0, 1.0], coefficients = [[]] }",
            "1 to MAX_MOTION_DEGREE + 1 = 8 coefficients",
        ),
        (
            "{ knots = [0.0, nan], coefficients = [[1.0]] }",
            "not finite",
        ),
        (
            "{ knots = [0.0, 1.0], coefficients = [[inf]] }",
            "not finite",
        ),
    ] {
        let e = error_of(&with_motion(motion));
        assert_mentions(&e, &["`constraint[0].motion`", reason]);
    }
    let e = error_of(&with_motion("{ knots = [0.0, 1.0], coefficent = [[1.0]] }"));
    assert_mentions(&e, &["unknown field `coefficent`", "knots", "coefficients"]);
}

#[test]
fn a_moving_plane_beside_a_ball_goes_through_automatic_differentiation() {
    // A ball in the same variant: no exact linear model, so the moving plane goes
    // through automatic differentiation with time as a state (SPEC 11).
    let text = with_motion("{ knots = [0.0, 1.0], coefficients = [[0.0, 0.1]] }").replace(
        "[[variant]]\nname = \"base\"",
        "[[variant]]\nname = \"base\"\n[[variant.constraint]]\nkind = \"ball\"\ncentre = [0.7, 0.3]\nradius = 0.5",
    );
    let scenario = Scenario::from_toml(&text, "s.toml").unwrap();
    let variant = &scenario.variants()[0];
    let model = scenario.constraint_model(variant).unwrap();
    let mut out = model.outputs().unwrap();
    model
        .evaluate_at(0.5, &[0.6, 0.3, 0.2, 0.0], &mut model.new_data(), &mut out)
        .unwrap();
    // y = x1 - 0.70 + 0.1 t, y' = x1' + 0.1.
    assert!((out.xi(0)[0] - (0.6 - 0.7 + 0.05)).abs() < 1e-15);
    assert!((out.xi(0)[1] - 0.3).abs() < 1e-15);
    scenario.dry_run().unwrap();
    // A ball's motion is one table per axis, not one table.
    let e = error_of(&VALID.replace(
        "[[variant]]\nname = \"base\"",
        "[[variant]]\nname = \"base\"\n[[variant.constraint]]\nkind = \"ball\"\ncentre = [0.7, 0.3]\nradius = 0.5\nmotion = { knots = [0.0, 1.0], coefficients = [[0.0]] }",
    ));
    assert_mentions(&e, &["motion", "expected a sequence"]);
}

#[test]
fn a_negative_constraint_margin_is_rejected() {
    for bad in ["-1e-8", "nan", "inf"] {
        let text = VALID.replace(
            "gamma = -18.0\n",
            &format!("gamma = -18.0\nconstraint_margin = {bad}\n"),
        );
        assert_mentions(
            &error_of(&text),
            &[
                "scenarios/broken.toml",
                "`constraint_margin`",
                "must be a finite margin >= 0",
            ],
        );
    }
    let text = VALID.replace(
        "gamma = -18.0\n",
        "gamma = -18.0\nconstraint_margin = 1e-8\n",
    );
    assert!(Scenario::from_toml(&text, "s.toml").is_ok());
}

/// A robot file with a moving keep-out sphere (SPEC 11); `MOTION` is replaced by
/// the sphere's `obstacle_motion`, `MOTIONS` by the spheres' `obstacle_motions`.
const MOVING_SPHERE: &str = r#"
name = "arm"
sampling_interval = 0.001
end_time = 0.01
gamma = -10.0

[plant]
kind = "robot"
urdf = "URDF"
configuration = [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]

[nominal]
kind = "cartesian_impedance"
stiffness = [800.0, 800.0, 800.0]
damping = [60.0, 60.0, 60.0]

[reference]
kind = "constant"
position = [0.46, 0.0, 0.40]

[[constraint]]
kind = "keep_out_sphere"
radius = 0.03
obstacle_centre = [0.8, 0.0, 0.4]
obstacle_radius = 0.05
obstacle_motion = MOTION

[[constraint]]
kind = "keep_out_spheres"
links = ["panda_link4", "panda_hand"]
radius = 0.08
obstacles = [[0.8, 0.5, 0.5, 0.05], [-0.5, 0.0, 0.6, 0.05]]
obstacle_motions = MOTIONS

[[variant]]
name = "base"

[[law]]
kind = "novel"
"#;

const STILL: &str = "{ knots = [0.0, 1.0], coefficients = [[0.0]] }";

fn moving_sphere(motion: &str, motions: &str) -> String {
    MOVING_SPHERE
        .replace(
            "URDF",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/panda/panda.urdf"),
        )
        .replace("MOTIONS", motions)
        .replace("MOTION", motion)
}

fn three(x: &str) -> String {
    format!("[{x}, {STILL}, {STILL}]")
}

#[test]
fn a_moving_obstacle_sphere_on_a_robot_is_accepted() {
    let speed = three("{ knots = [0.0, 10.0], coefficients = [[0.0, -0.1]] }");
    let text = moving_sphere(&speed, &format!("[{}, {}]", three(STILL), speed));
    let scenario = Scenario::from_toml(&text, "s.toml").unwrap_or_else(|e| panic!("{e}"));
    let variant = &scenario.variants()[0];
    let model = scenario.constraint_model(variant).unwrap();
    // 1 + 2 links x 2 obstacles rows.
    assert_eq!(model.relative_degrees().len(), 5);
    // The sphere's own value at t moves with its obstacle, and the monitor that
    // the metrics use evaluates it at the time it is given.
    let x = scenario.simulation().unwrap().initial_state;
    let mut monitor = scenario.monitor(variant).unwrap();
    let (mut at0, mut at1) = (vec![0.0; 5], vec![0.0; 5]);
    monitor.values_at(0.0, &x, &mut at0).unwrap();
    monitor.values_at(1.0, &x, &mut at1).unwrap();
    // The obstacle came 0.1 m closer along x, towards the tool at x = 0.46.
    assert!((at1[0] - at0[0] - 0.1).abs() < 2e-3, "{at0:?} {at1:?}");
    // Link by link: rows 1, 3 (obstacle 0 on panda_link4, panda_hand) stay,
    // rows 2, 4 (obstacle 1) move.
    assert_eq!((at0[1], at0[3]), (at1[1], at1[3]));
    assert!(at1[2] != at0[2] && at1[4] != at0[4]);
}

#[test]
fn broken_obstacle_motions_are_rejected_with_the_field() {
    let still3 = three(STILL);
    let both = format!("[{still3}, {still3}]");
    for (motion, reason) in [
        (
            "{ knots = [0.0, 0.0], coefficients = [[0.0]] }",
            "knots must be strictly increasing",
        ),
        (
            "{ knots = [0.0, 1.0], coefficients = [[0.0], [1.0]] }",
            "expected length 1, got 2",
        ),
        (
            "{ knots = [0.0, nan], coefficients = [[1.0]] }",
            "not finite",
        ),
        (
            "{ knots = [0.0, 1.0], coefficients = [[inf]] }",
            "not finite",
        ),
    ] {
        // On the single sphere, in its y axis.
        let bad = format!("[{STILL}, {motion}, {STILL}]");
        let e = error_of(&moving_sphere(&bad, &both));
        assert_mentions(&e, &["`constraint[0].obstacle_motion[1]`", reason]);
        // On the second obstacle of the spheres, in its x axis.
        let e = error_of(&moving_sphere(
            &still3,
            &format!("[{still3}, {}]", three(motion)),
        ));
        assert_mentions(&e, &["`constraint[1].obstacle_motions[1][0]`", reason]);
    }
    // Two axes instead of three, and one obstacle's motions for two obstacles.
    let e = error_of(&moving_sphere(&format!("[{STILL}, {STILL}]"), &both));
    assert_mentions(&e, &["obstacle_motion", "expected an array of length 3"]);
    let e = error_of(&moving_sphere(&still3, &format!("[{still3}]")));
    assert_mentions(
        &e,
        &[
            "`constraint[1].obstacle_motions`",
            "one entry (three motions) per obstacle: 2",
        ],
    );
    // A typo inside a motion.
    let e = error_of(&moving_sphere(
        &format!("[{STILL}, {STILL}, {{ knots = [0.0, 1.0], coefficent = [[1.0]] }}]"),
        &both,
    ));
    assert_mentions(&e, &["unknown field `coefficent`"]);
}

/// `VALID` with an obstacle in the variant whose centre moves by `motion`.
fn with_moving_obstacle(motion: &str) -> String {
    VALID.replace(
        "[[variant]]\nname = \"base\"",
        &format!(
            "[[variant]]\nname = \"base\"\n[[variant.constraint]]\nkind = \"obstacle\"\n\
             centre = [0.6, 0.1]\nradius = 0.05\nmotion = {motion}"
        ),
    )
}

#[test]
fn broken_sphere_motions_are_rejected_with_the_field() {
    let good = "{ knots = [0.0, 1.0], coefficients = [[0.0, 0.1]] }";
    let e = error_of(&with_moving_obstacle(&format!("[{good}]")));
    assert_mentions(
        &e,
        &[
            "scenarios/broken.toml",
            "`variant[0].constraint[0].motion`",
            "must have 2 entries (one motion of the centre per axis), got 1",
        ],
    );
    for (broken, reason) in [
        (
            "{ knots = [1.0, 0.0], coefficients = [[0.0]] }",
            "strictly increasing",
        ),
        ("{ knots = [0.0], coefficients = [] }", "at least two knots"),
        (
            "{ knots = [0.0, 1.0], coefficients = [[nan]] }",
            "not finite",
        ),
        (
            "{ knots = [0.0, 1.0, 2.0], coefficients = [[0.0]] }",
            "expected length 2, got 1",
        ),
    ] {
        let e = error_of(&with_moving_obstacle(&format!("[{good}, {broken}]")));
        assert_mentions(&e, &["`variant[0].constraint[0].motion[1]`", reason]);
    }
    let e = error_of(&with_moving_obstacle(
        "[{ knots = [0.0, 1.0], coefficients = [[0.0]] }, { knots = [0.0, 1.0], coef = [[0.0]] }]",
    ));
    assert_mentions(&e, &["unknown field `coef`", "knots", "coefficients"]);
    let e = error_of(&with_moving_obstacle("[1.0, 2.0]"));
    assert_mentions(&e, &["motion"]);
}

#[test]
fn a_moving_obstacle_moves_its_outline_and_its_values_on_every_position_plant() {
    let motion = "[{ knots = [0.0, 0.2], coefficients = [[0.0, 0.5]] }, \
                  { knots = [0.0, 0.2], coefficients = [[0.0, 0.0, 1.0]] }]";
    let text = with_moving_obstacle(motion);
    let plants = [
        "[plant]\nkind = \"cartesian_robot\"\nmass = [15.0, 15.0]",
        "[plant]\nkind = \"damped_robot\"\nmass = [15.0, 15.0]\nviscous = [1.0, 1.0]\n\
         cubic = [0.0, 0.0]\nsubsteps = 2",
    ];
    for plant in plants {
        let text = text.replace(
            "[plant]\nkind = \"cartesian_robot\"\nmass = [15.0, 15.0]",
            plant,
        );
        let scenario = Scenario::from_toml(&text, "s.toml").unwrap();
        let variant = &scenario.variants()[0];
        assert!(variant.moves());
        assert!(!variant.is_linear());
        let obstacle = &variant.constraints[1];
        match obstacle.outline_at(0.1) {
            Some(invariance_sim::Outline::Circle { centre, radius }) => {
                assert!((centre.0 - 0.65).abs() < 1e-15 && (centre.1 - 0.11).abs() < 1e-15);
                assert_eq!(radius, 0.05);
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(obstacle.motion_instants(), vec![0.0, 0.2]);
        let model = scenario.constraint_model(variant).unwrap();
        assert_eq!(model.state_dim(), 4);
        let mut out = model.outputs().unwrap();
        // At t = 0.1 the centre is at (0.65, 0.11) moving at (0.5, 0.2).
        let x = [0.7, 0.12, 0.1, -0.1];
        model
            .evaluate_at(0.1, &x, &mut model.new_data(), &mut out)
            .unwrap();
        let e = [0.7 - 0.65, 0.12 - 0.11];
        let ev = [0.1 - 0.5, -0.1 - 0.2];
        assert!((out.xi(1)[0] - (0.0025 - e[0] * e[0] - e[1] * e[1])).abs() < 1e-15);
        assert!((out.xi(1)[1] + 2.0 * (e[0] * ev[0] + e[1] * ev[1])).abs() < 1e-15);
        // The shared wall does not move: its outputs are those at rest.
        assert!((out.xi(0)[0] - (0.7 - 0.7)).abs() < 1e-15);
        let mut at_rest = model.outputs().unwrap();
        model
            .evaluate_at(0.0, &x, &mut model.new_data(), &mut at_rest)
            .unwrap();
        assert_eq!(at_rest.xi(0), out.xi(0));
        assert!(at_rest.xi(1)[0] != out.xi(1)[0]);
        scenario.dry_run().unwrap();
    }
}

#[test]
fn a_moving_ball_on_an_integrator_chain_goes_through_automatic_differentiation() {
    let text = VALID
        .replace(
            "[plant]\nkind = \"cartesian_robot\"\nmass = [15.0, 15.0]",
            "[plant]\nkind = \"integrator_chain\"\naxes = 2\norder = 1",
        )
        .replace(
            "[nominal]\nkind = \"impedance\"\nstiffness = [600.0, 600.0]\ndamping = [80.0, 80.0]",
            "[nominal]\nkind = \"state_feedback\"\ngains = [1.0]",
        )
        .replace(
            "[[variant]]\nname = \"base\"",
            "[[variant]]\nname = \"base\"\n[[variant.constraint]]\nkind = \"ball\"\n\
             centre = [0.6, 0.3]\nradius = 0.3\nmotion = [{ knots = [0.0, 1.0], \
             coefficients = [[0.0, 0.2]] }, { knots = [0.0, 1.0], coefficients = [[0.0]] }]",
        );
    let scenario = Scenario::from_toml(&text, "s.toml").unwrap();
    let variant = &scenario.variants()[0];
    let model = scenario.constraint_model(variant).unwrap();
    assert_eq!(model.relative_degrees(), &[1, 1]);
    let mut out = model.outputs().unwrap();
    // h = |q - c(t)|^2 - r^2 with c(0.5) = (0.7, 0.3); b = dh/dt = -2 (q - c) c'.
    model
        .evaluate_at(0.5, &[0.8, 0.3], &mut model.new_data(), &mut out)
        .unwrap();
    assert!((out.xi(1)[0] - (0.01 - 0.09)).abs() < 1e-15);
    assert!((out.b(1) - (-2.0 * 0.1 * 0.2)).abs() < 1e-15);
    scenario.dry_run().unwrap();
}

#[test]
fn a_moving_plane_and_a_moving_obstacle_are_monitored_at_their_own_times() {
    // The wall x1 - 0.70 + 0.5 t^2 <= 0 and the obstacle centred at (0.6 + t, 0.1).
    let text = with_moving_obstacle(
        "[{ knots = [0.0, 1.0], coefficients = [[0.0, 1.0]] }, \
         { knots = [0.0, 1.0], coefficients = [[0.0]] }]",
    )
    .replacen(
        "offset = -0.70\n",
        "offset = -0.70\nmotion = { knots = [0.0, 1.0], coefficients = [[0.0, 0.0, 0.5]] }\n",
        1,
    );
    let scenario = Scenario::from_toml(&text, "s.toml").unwrap();
    let variant = &scenario.variants()[0];
    let model = scenario.constraint_model(variant).unwrap();
    let mut out = model.outputs().unwrap();
    let x = [0.62, 0.12, 0.3, 0.0];
    model
        .evaluate_at(0.25, &x, &mut model.new_data(), &mut out)
        .unwrap();
    // The plane through automatic differentiation: y' = x1' + t, b = m'' = 1.
    assert!((out.xi(0)[0] - (0.62 - 0.70 + 0.5 * 0.0625)).abs() < 1e-15);
    assert!((out.xi(0)[1] - (0.3 + 0.25)).abs() < 1e-15);
    assert!((out.b(0) - 1.0).abs() < 1e-15);
    // The monitor: each inter-sample point at its own time.
    let mut monitor = scenario.monitor(variant).unwrap();
    let points = 10;
    let states: Vec<f64> = (0..points).flat_map(|_| x).collect();
    let (start, interval) = (0.25, 0.011);
    let (mut scratch, mut max) = ([0.0; 2], [f64::NEG_INFINITY; 2]);
    monitor
        .raise_max_at(start, interval, &states, &mut scratch, &mut max)
        .unwrap();
    let times = (1..=points).map(|j| start + interval * j as f64 / (points as f64 + 1.0));
    let (mut wall, mut obstacle) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for t in times {
        wall = wall.max(0.62 - 0.70 + 0.5 * t * t);
        let e = [0.62 - (0.6 + t), 0.12 - 0.1];
        obstacle = obstacle.max(0.0025 - e[0] * e[0] - e[1] * e[1]);
    }
    assert!((max[0] - wall).abs() < 1e-15, "{} {wall}", max[0]);
    assert!((max[1] - obstacle).abs() < 1e-15, "{} {obstacle}", max[1]);
    // Not the values at the start of the interval.
    monitor.values_at(start, &x, &mut scratch).unwrap();
    assert!(max[0] > scratch[0] && max[1] != scratch[1]);
}

/// `VALID` whose wall `x1 <= 0.70` turns by `normal_motion` (and moves by `motion`).
fn with_turning_wall(normal_motion: &str, motion: Option<&str>) -> String {
    let offset = match motion {
        Some(m) => format!("offset = -0.70\nmotion = {m}\nnormal_motion = {normal_motion}\n"),
        None => format!("offset = -0.70\nnormal_motion = {normal_motion}\n"),
    };
    VALID.replacen("offset = -0.70\n", &offset, 1)
}

#[test]
fn a_turning_plane_goes_through_automatic_differentiation_with_its_normal_at_t() {
    // n(t) = (1, 0) + (0, 0.5 t^2) and the offset -0.70 + 0.1 t on [0, 1].
    let text = with_turning_wall(
        "[{ knots = [0.0, 1.0], coefficients = [[0.0]] }, \
         { knots = [0.0, 1.0], coefficients = [[0.0, 0.0, 0.5]] }]",
        Some("{ knots = [0.0, 1.0], coefficients = [[0.0, 0.1]] }"),
    );
    let scenario = Scenario::from_toml(&text, "s.toml").unwrap_or_else(|e| panic!("{e}"));
    let variant = &scenario.variants()[0];
    assert!(variant.moves() && !variant.is_linear() && variant.planes.is_empty());
    let model = scenario.constraint_model(variant).unwrap();
    assert_eq!(model.relative_degrees(), &[2]);
    let mut out = model.outputs().unwrap();
    let (q, v, t) = ([0.62, 0.12], [0.3, -0.2], 0.4);
    let x = [q[0], q[1], v[0], v[1]];
    model
        .evaluate_at(t, &x, &mut model.new_data(), &mut out)
        .unwrap();
    // y = n(t).q + d(t), y' = n.q' + n'.q + d', b = 2 n'.q' + n''.q + d'',
    // a = n(t) / 15 with n = (1, 0.5 t^2), n' = (0, t), n'' = (0, 1).
    let n = [1.0, 0.5 * t * t];
    let y = n[0] * q[0] + n[1] * q[1] - 0.70 + 0.1 * t;
    let dy = n[0] * v[0] + n[1] * v[1] + t * q[1] + 0.1;
    let b = 2.0 * t * v[1] + q[1];
    assert!((out.xi(0)[0] - y).abs() < 1e-15, "{} {y}", out.xi(0)[0]);
    assert!((out.xi(0)[1] - dy).abs() < 1e-15, "{} {dy}", out.xi(0)[1]);
    assert!((out.b(0) - b).abs() < 1e-14, "{} {b}", out.b(0));
    assert!((out.a(0)[0] - n[0] / 15.0).abs() < 1e-15);
    assert!((out.a(0)[1] - n[1] / 15.0).abs() < 1e-15);
    // The figures draw the wall turned, at the knots of every motion.
    let wall = &variant.constraints[0];
    assert_eq!(wall.motion_instants(), vec![0.0, 1.0]);
    match wall.outline_at(t) {
        Some(invariance_sim::Outline::Line { a, b, c }) => {
            assert_eq!((a, b), (n[0], n[1]));
            assert!((c - (-0.70 + 0.1 * t)).abs() < 1e-15);
        }
        other => panic!("{other:?}"),
    }
    // The monitor judges the wall at the time it is given.
    let mut monitor = scenario.monitor(variant).unwrap();
    let mut value = [0.0];
    monitor.values_at(t, &x, &mut value).unwrap();
    assert!((value[0] - y).abs() < 1e-15);
    scenario.dry_run().unwrap();
    // Only the normal turning: the offset is at rest.
    let text = with_turning_wall(
        "[{ knots = [0.0, 1.0], coefficients = [[0.0]] }, \
         { knots = [0.0, 1.0], coefficients = [[0.0, 0.2]] }]",
        None,
    );
    let scenario = Scenario::from_toml(&text, "s.toml").unwrap_or_else(|e| panic!("{e}"));
    let variant = &scenario.variants()[0];
    let model = scenario.constraint_model(variant).unwrap();
    let mut out = model.outputs().unwrap();
    model
        .evaluate_at(0.5, &x, &mut model.new_data(), &mut out)
        .unwrap();
    assert!((out.xi(0)[0] - (q[0] + 0.1 * q[1] - 0.70)).abs() < 1e-15);
    assert!((out.b(0) - 2.0 * 0.2 * v[1]).abs() < 1e-15);
}

#[test]
fn broken_normal_motions_are_rejected_with_the_field() {
    let good = "{ knots = [0.0, 1.0], coefficients = [[0.0, 0.1]] }";
    let e = error_of(&with_turning_wall(&format!("[{good}]"), None));
    assert_mentions(
        &e,
        &[
            "`constraint[0].normal_motion`",
            "must have 2 entries (one motion of the normal per axis), got 1",
        ],
    );
    for (broken, reason) in [
        (
            "{ knots = [1.0, 0.0], coefficients = [[0.0]] }",
            "strictly increasing",
        ),
        (
            "{ knots = [0.0, 1.0], coefficients = [[inf]] }",
            "not finite",
        ),
    ] {
        let e = error_of(&with_turning_wall(&format!("[{good}, {broken}]"), None));
        assert_mentions(&e, &["`constraint[0].normal_motion[1]`", reason]);
    }
    let e = error_of(&with_turning_wall("[1.0, 2.0]", None));
    assert_mentions(&e, &["normal_motion"]);
}

#[test]
fn a_robot_plane_moves_along_its_normal_and_cannot_turn() {
    let still3 = three(STILL);
    let base = moving_sphere(&still3, &format!("[{still3}, {still3}]"));
    // The tool plane 2 x - 1.6 <= 0 (x <= 0.8), its h moved by m(t) = 0.2 t.
    let moving = "motion = { knots = [0.0, 1.0], coefficients = [[0.0, 0.2]] }";
    let plane = format!(
        "[[constraint]]\nkind = \"plane\"\nnormal = [2.0, 0.0, 0.0]\noffset = -1.6\n{moving}\n\n"
    );
    let text = base.replacen("[[variant]]", &format!("{plane}[[variant]]"), 1);
    let scenario = Scenario::from_toml(&text, "s.toml").unwrap_or_else(|e| panic!("{e}"));
    let variant = &scenario.variants()[0];
    let model = scenario.constraint_model(variant).unwrap();
    // 1 sphere + 2 links x 2 obstacles + the plane, last.
    let rows = model.relative_degrees().len();
    assert_eq!(rows, 6);
    let x = scenario.simulation().unwrap().initial_state;
    let (mut at0, mut at1) = (model.outputs().unwrap(), model.outputs().unwrap());
    model
        .evaluate_at(0.0, &x, &mut model.new_data(), &mut at0)
        .unwrap();
    model
        .evaluate_at(0.5, &x, &mut model.new_data(), &mut at1)
        .unwrap();
    // The library's plane is the unit one, x - 0.8 + m(t) / 2: 0.05 m closer at
    // 0.5 s; at rest (q' = 0) y' is m' / 2 = 0.1 at both times; a and b
    // unchanged (m'' = 0).
    let last = rows - 1;
    assert!((at1.xi(last)[0] - at0.xi(last)[0] - 0.05).abs() < 1e-15);
    assert!(x[7..].iter().all(|&v| v == 0.0));
    assert!((at0.xi(last)[1] - 0.1).abs() < 1e-15 && (at1.xi(last)[1] - 0.1).abs() < 1e-15);
    assert_eq!((at1.a(last), at1.b(last)), (at0.a(last), at0.b(last)));
    // The monitor judges it at the time it is given.
    let mut monitor = scenario.monitor(variant).unwrap();
    let (mut v0, mut v1) = (vec![0.0; rows], vec![0.0; rows]);
    monitor.values_at(0.0, &x, &mut v0).unwrap();
    monitor.values_at(0.5, &x, &mut v1).unwrap();
    assert!((v1[last] - v0[last] - 0.05).abs() < 1e-15);
    scenario.dry_run().unwrap();
    // A turning plane needs automatic differentiation, which the arm does not use.
    let turning = text.replacen(moving, &format!("normal_motion = {still3}"), 1);
    let e = error_of(&turning);
    assert_mentions(
        &e,
        &["`constraint[2].normal_motion`", "cannot turn", "SPEC 11"],
    );
}

#[test]
fn a_kind_on_a_plant_it_does_not_apply_to_is_refused_with_its_name() {
    // The robot kinds of the robot file, on the Cartesian robot.
    let robot = moving_sphere(
        &three(STILL),
        &format!("[{}, {}]", three(STILL), three(STILL)),
    );
    for kind in ["keep_out_sphere", "keep_out_spheres"] {
        let at = robot.find(&format!("kind = \"{kind}\"")).unwrap();
        let end = at + robot[at..].find("\n\n").unwrap();
        let table = robot[at..end]
            .lines()
            .filter(|l| !l.starts_with("obstacle_motion"))
            .collect::<Vec<_>>()
            .join("\n");
        let text = VALID.replacen(
            "kind = \"plane\"\nnormal = [1.0, 0.0]\noffset = -0.70",
            &table,
            1,
        );
        assert_mentions(
            &error_of(&text),
            &[
                &format!("field `constraint[0].kind` = \"{kind}\""),
                "needs a plant of kind \"robot\"",
            ],
        );
    }
    // A position kind on the robot.
    let ball = "[[constraint]]\nkind = \"ball\"\ncentre = [0.5, 0.0, 0.4]\nradius = 0.5\n\n";
    let text = robot.replacen("[[variant]]", &format!("{ball}[[variant]]"), 1);
    assert_mentions(
        &error_of(&text),
        &[
            "field `constraint[2].kind` = \"ball\"",
            "a function of a Cartesian position state; on a robot use keep_out_sphere",
        ],
    );
}

#[test]
fn the_unfiltered_run_written_nominal_is_read_with_a_deprecation_warning() {
    let law = |kind: &str| {
        VALID.replace(
            "[[law]]\nkind = \"euler\"",
            &format!("[[law]]\nkind = \"euler\"\n\n[[law]]\nkind = \"{kind}\""),
        )
    };
    let current = Scenario::from_toml(&law("unfiltered"), "s.toml").unwrap();
    assert_eq!(current.laws()[2].name(), "unfiltered");
    assert!(current.warnings().is_empty(), "{:?}", current.warnings());
    let old = Scenario::from_toml(&law("nominal"), "s.toml").unwrap();
    assert_eq!(old.laws(), current.laws());
    assert_eq!(
        old.warnings(),
        [
            "law[2]: kind = \"nominal\" is deprecated: write kind = \"unfiltered\" (read as \
          `unfiltered` until 0.2)"
        ]
    );
}
