//! When the plant is not the model (SPEC 14): the model error the simulation
//! records against its closed form, the actuation delay and the measurement
//! noise of the simulation, and the shipped scenarios `paper-fig3-model-error`
//! and `panda-model-error` (shortened) against the targets of their issue: the
//! robust novel and smooth laws keep every constraint at the samples and between
//! them (the Panda to the margin of SPEC 12 its file sets) and never claim a
//! guarantee the plant broke; the plain laws lose something.

use invariance_sim::{Metrics, Scenario, Trace};

// The shared helpers this file does not use (`shortened`) are for the others.
#[allow(dead_code)]
mod common;
use common::{shipped, SCENARIOS};

/// The shipped file `name` with `end_time` replaced, every law kept.
fn with_end_time(name: &str, end_time: &str) -> Scenario {
    let text = shipped(name)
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
    Scenario::from_toml(&text, format!("{SCENARIOS}/{name}")).unwrap_or_else(|e| panic!("{e}"))
}

fn metrics_of<'a>(
    runs: &'a [(String, String, Trace)],
    variant: &str,
    law: &str,
) -> (Metrics, &'a Trace) {
    let (_, _, trace) = runs
        .iter()
        .find(|(v, l, _)| v == variant && l == law)
        .unwrap_or_else(|| panic!("no run {variant} / {law}"));
    (trace.metrics(), trace)
}

#[test]
fn the_recorded_model_error_of_a_heavier_cartesian_plant_is_its_closed_form() {
    // Model 15 kg, plant 18 kg: for the plane n^T x <= c the pseudo input is
    // n^T u / m, so z_true - z = n^T u_applied (1/18 - 1/15), the applied command
    // being the one computed at the sample, or on `h1-delay` the one before.
    let scenario = with_end_time("paper-fig3-model-error.toml", "2.0");
    let law = &scenario.laws()[2];
    assert_eq!(law.name(), "novel");
    for variant in scenario.variants() {
        let trace = scenario.run(&variant, law, &mut |_| {}).unwrap();
        let (l, m) = (trace.constraints, trace.input_dim);
        let normals: Vec<Vec<f64>> = variant.planes.iter().map(|p| p.normal.clone()).collect();
        assert_eq!(normals.len(), l);
        let delayed = variant.name == "h1-delay";
        let error_gain = match variant.name.as_str() {
            "h1-noise" => 0.0,
            _ => 1.0 / 18.0 - 1.0 / 15.0,
        };
        if error_gain == 0.0 {
            // The plant is the model: nothing recorded, nothing claimed broken.
            assert!(trace.model_error.is_empty());
            continue;
        }
        assert_eq!(trace.model_error.len(), trace.samples() * l);
        let mut largest = 0.0_f64;
        for k in 0..trace.samples() {
            let applied: Vec<f64> = match (delayed, k) {
                (true, 0) => vec![0.0; m],
                (true, _) => trace.u[(k - 1) * m..k * m].to_vec(),
                (false, _) => trace.u[k * m..(k + 1) * m].to_vec(),
            };
            for (i, n) in normals.iter().enumerate() {
                let expected: f64 =
                    error_gain * n.iter().zip(&applied).map(|(a, b)| a * b).sum::<f64>();
                let got = trace.model_error[k * l + i];
                assert!(
                    (got - expected).abs() <= 1e-9 * (1.0 + expected.abs()),
                    "{} sample {k} row {i}: {got} against {expected}",
                    variant.name
                );
                largest = largest.max(expected.abs());
            }
        }
        assert!(largest > 0.0);
        let recorded = trace.metrics().max_model_error;
        assert!(
            (recorded - largest).abs() <= 1e-12 * largest,
            "{recorded} against {largest}"
        );
        // The plain law declares no bound: no ratio.
        assert_eq!(trace.metrics().max_model_error_over_bound, None);
    }
}

/// The message of the error `text` gives.
fn error_of(text: &str) -> String {
    match Scenario::from_toml(text, format!("{SCENARIOS}/broken.toml")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => {
            let message = e.to_string();
            eprintln!("{message}");
            message
        }
    }
}

#[test]
fn broken_true_plants_and_model_errors_are_named() {
    let paper = shipped("paper-fig3-model-error.toml");
    let panda = shipped("panda-model-error.toml");
    let cases: Vec<(String, &[&str])> = vec![
        (
            paper.replace(
                "mass = [18.0, 18.0, 18.0]   # the plant: 18 kg I3",
                "mass = [18.0, 0.0, 18.0]",
            ),
            &["true_plant.mass", "> 0"],
        ),
        (
            paper.replace(
                "mass = [18.0, 18.0, 18.0]   # the plant: 18 kg I3",
                "mass = [18.0]",
            ),
            &["true_plant.mass", "3 entries"],
        ),
        (
            paper.replace(
                "mass = [18.0, 18.0, 18.0]   # the plant: 18 kg I3",
                "inertia_scale = 1.1",
            ),
            &["true_plant.inertia_scale", "cartesian_robot"],
        ),
        (
            paper.replace("position = 1e-5", "position = -1e-5"),
            &["variant[3].true_plant.measurement_noise.position"],
        ),
        (
            paper.replace(
                "gain = 0.16666666666666666 }\nactuation_delay = true\n\n[[law]]\nkind = \"novel\"",
                "gain = -0.5 }\nactuation_delay = true\n\n[[law]]\nkind = \"novel\"",
            ),
            &["law[1].model_error", "gain"],
        ),
        (
            paper.replacen("actuation_delay = true\n", "actuation_delay = 1\n", 1),
            &["actuation_delay", "true or false"],
        ),
        (
            panda.replacen(
                "link = \"panda_hand\", mass = 0.5, point",
                "link = \"no_such_link\", mass = 0.5, point",
                1,
            ),
            &["variant[0].true_plant", "no_such_link"],
        ),
        (
            panda.replacen("relative_inertia = 0.1", "relative_inertia = 1.0", 1),
            &["law[1].model_error", "relative inertia"],
        ),
        (
            paper.replacen("gain = 0.16666666666666666", "relative_inertia = 0.1", 1),
            &["law[1].model_error", "bounds of a robot plant"],
        ),
        (
            paper.replacen("{ gain = 0.16666666666666666 }", "{}", 1),
            &["law[1].model_error", "names no source"],
        ),
        (
            paper.replacen(
                "kind = \"standard\"\n",
                "kind = \"unfiltered\"\nmodel_error = { gain = 0.1 }\n",
                1,
            ),
            &["unfiltered run takes no"],
        ),
    ];
    // A gain error needs no box: the filter evaluates it at its command (SPEC
    // 14.6), so the file without its input limits is accepted.
    let unbounded = paper.replacen("input_limits = {", "# input_limits = {", 1);
    assert_ne!(unbounded, paper);
    Scenario::from_toml(&unbounded, format!("{SCENARIOS}/unbounded.toml"))
        .unwrap_or_else(|e| panic!("a gain error without input limits: {e}"));
    for (text, parts) in &cases {
        assert_ne!(text, &paper, "{parts:?}: the edit did not apply");
        assert_ne!(text, &panda, "{parts:?}: the edit did not apply");
        let message = error_of(text);
        for part in *parts {
            assert!(message.contains(part), "{message}\n  lacks {part}");
        }
    }
}

/// The runs of `scenario` for the variants `variants` and the laws `laws`.
fn runs_of(scenario: &Scenario, variants: &[&str], laws: &[&str]) -> Vec<(String, String, Trace)> {
    let mut runs = Vec::new();
    for variant in scenario.variants() {
        if !variants.contains(&variant.name.as_str()) {
            continue;
        }
        for law in scenario.laws() {
            if !laws.contains(&law.name()) {
                continue;
            }
            let trace = scenario
                .run(&variant, law, &mut |_| {})
                .unwrap_or_else(|e| panic!("{} / {}: {e}", variant.name, law.name()));
            runs.push((variant.name.clone(), law.name().to_string(), trace));
        }
    }
    runs
}

#[test]
fn on_the_heavier_plant_the_robust_laws_keep_every_plane_and_the_plain_novel_law_does_not() {
    // The whole 60 s of the file (the planes are first reached after 10 s).
    let scenario = with_end_time("paper-fig3-model-error.toml", "60.0");
    let laws = ["novel", "novel-robust", "smooth", "smooth-robust"];
    let runs = runs_of(&scenario, &["h1", "h3", "h1-delay"], &laws);
    assert_eq!(runs.len(), 12);
    for variant in ["h1", "h3", "h1-delay"] {
        for law in ["novel-robust", "smooth-robust"] {
            let (m, _) = metrics_of(&runs, variant, law);
            // At the samples and at the inter-sample points: exactly.
            assert_eq!(m.max_violation, 0.0, "{variant} / {law}");
            assert_eq!(m.false_guarantee_steps, 0, "{variant} / {law}");
            // The gain bound holds (at a corner of the box it is attained).
            let ratio = m.max_model_error_over_bound.unwrap();
            assert!(ratio > 0.0 && ratio <= 1.0, "{variant} / {law}: {ratio}");
        }
        // The plain novel law crosses (by about a micrometre), and its report
        // claimed the guarantee at samples whose interval the plant broke.
        let (plain, _) = metrics_of(&runs, variant, "novel");
        assert!(
            plain.max_violation > 1e-8,
            "{variant}: {}",
            plain.max_violation
        );
        assert!(plain.false_guarantee_steps > 0, "{variant}");
        assert_eq!(plain.max_model_error_over_bound, None);
        // The plain smooth law keeps the planes on this plant too (its braking
        // is gentler than the heavier plant's shortfall).
        assert_eq!(metrics_of(&runs, variant, "smooth").0.max_violation, 0.0);
    }
    // Without the prediction through the delay the plain novel law crosses by
    // far more than on the prompt plant (1.3e-4 against 1.3e-6 m measured).
    let prompt = metrics_of(&runs, "h1", "novel").0.max_violation;
    let late = metrics_of(&runs, "h1-delay", "novel").0.max_violation;
    assert!(late > 10.0 * prompt, "{late} against {prompt}");
    // What the robust laws cost (docs/results.md), with the bound at their
    // command and the rounds that start from the plain law (SPEC 14.6): on h1
    // both track as the plain laws do (rms within 0.1 % measured) at no more
    // total variation (novel 15539 against 16853 N, smooth 33.3 against 41.0);
    // the novel law switches more often (634 against 100). On h3, at the corner
    // the box cannot brake at gamma, the robust laws pay in total variation.
    let plain = metrics_of(&runs, "h1", "novel").0;
    let robust = metrics_of(&runs, "h1", "novel-robust").0;
    assert!(robust.switches > plain.switches && robust.switches < 10 * plain.switches);
    for law in ["novel", "smooth"] {
        let plain = metrics_of(&runs, "h1", law).0;
        let robust = metrics_of(&runs, "h1", &format!("{law}-robust")).0;
        let rms = robust.rms_tracking / plain.rms_tracking;
        assert!((rms - 1.0).abs() < 0.01, "{law}: {rms}");
        assert!(
            robust.total_variation_u <= plain.total_variation_u,
            "{law}: {} against {}",
            robust.total_variation_u,
            plain.total_variation_u
        );
    }
    for law in ["novel", "smooth"] {
        let plain = metrics_of(&runs, "h3", law).0;
        let robust = metrics_of(&runs, "h3", &format!("{law}-robust")).0;
        assert!(
            robust.total_variation_u > 10.0 * plain.total_variation_u,
            "{law}"
        );
    }
}

#[test]
fn on_the_panda_the_helpers_bounds_hold_at_the_command_and_the_reports_stay_honest() {
    // 2 s of the file (the nominal controller pushes the tool axis out of the
    // cone at once). What the runs show (docs/results.md): the plain laws cross
    // by little; the robust ones, with the helpers' bounds at their commands
    // (SPEC 14.6), hold them, claim the guarantee at most samples and never one
    // the plant broke where the bound is declared, and lose it (saying so) where
    // the bound's braking exceeds what the URDF efforts leave.
    let scenario = with_end_time("panda-model-error.toml", "2.0");
    let laws = ["novel", "novel-robust", "smooth", "smooth-robust"];
    let runs = runs_of(&scenario, &["payload", "inertia", "delay"], &laws);
    assert_eq!(runs.len(), 12);
    for (variant, law, trace) in &runs {
        let m = trace.metrics();
        eprintln!(
            "{variant} {law}: max_violation {:.3e} switches {} rms {:.4e} model error {:.3e} ratio {:?} lost {} false {}",
            m.max_violation,
            m.switches,
            m.rms_tracking,
            m.max_model_error,
            m.max_model_error_over_bound,
            m.guarantee_lost_steps,
            m.false_guarantee_steps
        );
        let bound_declared = variant != "delay";
        if law.ends_with("-robust") {
            // The declared bound at the command holds where the plant's
            // dynamics differ (at most 0.78 of it over 20 s measured), and no
            // report claims a guarantee the plant broke.
            if bound_declared {
                let ratio = m.max_model_error_over_bound.unwrap();
                assert!(ratio > 0.0 && ratio <= 1.0, "{variant} / {law}: {ratio}");
                assert_eq!(m.false_guarantee_steps, 0, "{variant} / {law}");
            }
            // Over these 2 s every constraint holds (over 20 s the joint
            // velocity limits and the cone do not: docs/results.md).
            assert_eq!(m.max_violation, 0.0, "{variant} / {law}");
            // The guarantee is claimed at most samples (over the box the bound
            // left none: every sample lost before SPEC 14.6; 548 of 2000 at
            // most measured, the smooth law on the delayed plant).
            assert!(
                m.guarantee_lost_steps < trace.samples() / 2,
                "{variant} / {law}"
            );
        } else {
            // The plain laws claim the guarantee at most samples (not where
            // the plant that is not the model left an invariant set: 596 of
            // 2000 samples for the novel law on the delayed plant).
            assert!(
                m.guarantee_lost_steps < trace.samples() / 2,
                "{variant} / {law}"
            );
            assert!(m.max_violation < 1e-4, "{variant} / {law}");
        }
    }
    // The plain novel law crosses the heavier links' constraints and the delayed
    // plant's, with claims the plant broke; the payload does not show in 2 s.
    for variant in ["inertia", "delay"] {
        let (m, _) = metrics_of(&runs, variant, "novel");
        assert!(m.max_violation > 0.0, "{variant}");
        assert!(m.false_guarantee_steps > 0, "{variant}");
    }
}

#[test]
fn axis_friction_of_the_plant_enters_the_model_error_as_a_command() {
    // An 18 kg plant with viscous friction 40 N s/m and Coulomb friction 3 N
    // (smoothed over 0.01 m/s) per axis: z_true = n^T (u - d v - F tanh(v /
    // v_s)) / 18, so the error is that minus n^T u / 15, at the recorded state.
    let text = shipped("paper-fig3-model-error.toml").replace(
        "true_plant = { mass = [18.0, 18.0, 18.0], actuation_delay = true }",
        "true_plant = { mass = [18.0, 18.0, 18.0], viscous = [40.0, 40.0, 40.0], coulomb = [3.0, 3.0, 3.0] }",
    );
    let text = text.replace("end_time = 60.0", "end_time = 2.0");
    let scenario =
        Scenario::from_toml(&text, format!("{SCENARIOS}/paper-fig3-model-error.toml")).unwrap();
    let variant = scenario
        .variants()
        .into_iter()
        .find(|v| v.name == "h1-delay")
        .unwrap();
    let trace = scenario
        .run(&variant, &scenario.laws()[2], &mut |_| {})
        .unwrap();
    let (l, m, n) = (trace.constraints, trace.input_dim, trace.state_dim);
    let mut largest_speed = 0.0_f64;
    for k in 0..trace.samples() {
        let u = &trace.u[k * m..(k + 1) * m];
        let v = &trace.state[k * n + m..(k + 1) * n];
        let effective: Vec<f64> = (0..m)
            .map(|j| u[j] - 40.0 * v[j] - 3.0 * (v[j] / 0.01).tanh())
            .collect();
        largest_speed = largest_speed.max(v.iter().fold(0.0, |a: f64, b| a.max(b.abs())));
        for (i, plane) in variant.planes.iter().enumerate() {
            let dot = |w: &[f64]| plane.normal.iter().zip(w).map(|(a, b)| a * b).sum::<f64>();
            let expected = dot(&effective) / 18.0 - dot(u) / 15.0;
            let got = trace.model_error[k * l + i];
            assert!(
                (got - expected).abs() <= 1e-9 * (1.0 + expected.abs()),
                "sample {k} row {i}: {got} against {expected}"
            );
        }
    }
    // The plant moved (3e-4 m/s at most in 2 s), so the friction terms, of up
    // to 40 * 3e-4 + 3 tanh(0.03) = 0.1 N, were far above the tolerance.
    assert!(largest_speed > 1e-4, "{largest_speed}");
}

#[test]
fn a_true_robot_equal_to_the_model_runs_as_the_model_with_no_model_error() {
    // `viscous = 0` makes the plant a true plant of its own (the rigid-body
    // plant with joint friction, and the constraints on its dynamics) with the
    // model's parameters: its run is the model's arm's, its model error zero to
    // rounding; with the payload the error is not.
    let text = shipped("panda-model-error.toml")
        .replace(
            "true_plant = { inertia_scale = 1.1 }",
            "true_plant = { viscous = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0] }",
        )
        .replace(
            "true_plant = { actuation_delay = true }",
            "true_plant = { actuation_delay = false }",
        )
        .replace("end_time = 20.0", "end_time = 0.2");
    let scenario =
        Scenario::from_toml(&text, format!("{SCENARIOS}/panda-model-error.toml")).unwrap();
    let variants = scenario.variants();
    let novel = &scenario.laws()[2];
    assert_eq!(novel.name(), "novel");
    let run = |name: &str| {
        let variant = variants.iter().find(|v| v.name == name).unwrap();
        scenario.run(variant, novel, &mut |_| {}).unwrap()
    };
    let same = run("inertia");
    let model = run("delay");
    let payload = run("payload");
    assert_eq!(same.model_error.len(), same.samples() * same.constraints);
    assert!(model.model_error.is_empty());
    let scale = same.u.iter().fold(1.0_f64, |a, b| a.max(b.abs()));
    let error = same.metrics().max_model_error;
    assert!(error < 1e-9 * scale, "{error} (commands up to {scale})");
    assert!(payload.metrics().max_model_error > 1e3 * error.max(1e-12));
    for (a, b) in same.state.iter().zip(&model.state) {
        assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "{a} against {b}");
    }
}

#[test]
fn on_the_panda_a_payload_declared_where_it_is_mounted_keeps_the_constraints() {
    // The whole 20 s of the file: with the payload's mass range declared at its
    // mounting point, the robust novel law keeps every constraint (velocity
    // limits and cone included) on the payload and inertia plants, at the
    // samples and between them, and the robust smooth law crosses by at most
    // 1.7e-6 (m on the box, rad on the cone, measured) at samples where the
    // robust targets admit no command and the plain law's command is given
    // (SPEC 14.6), which the reports say; no report claims a guarantee the plant
    // broke (docs/results.md). With the box of points around it the velocity
    // limits are crossed by up to 0.78 rad/s, which the same table shows.
    let scenario = with_end_time("panda-model-error.toml", "20.0");
    let laws = ["novel-robust-mounted", "smooth-robust-mounted"];
    let runs = runs_of(&scenario, &["payload", "inertia"], &laws);
    assert_eq!(runs.len(), 4);
    for (variant, law, trace) in &runs {
        let m = trace.metrics();
        if law.starts_with("novel") {
            assert_eq!(m.max_violation, 0.0, "{variant} / {law}");
        } else {
            assert!(
                m.max_violation < 1e-5,
                "{variant} / {law}: {}",
                m.max_violation
            );
        }
        assert_eq!(m.false_guarantee_steps, 0, "{variant} / {law}");
        let ratio = m.max_model_error_over_bound.unwrap();
        assert!(ratio > 0.0 && ratio <= 1.0, "{variant} / {law}: {ratio}");
    }
}
