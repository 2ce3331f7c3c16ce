//! Sweeps: every row is the run of the file with its values written in, whatever
//! the number of threads; wrong keys and bad points give clear errors.

use invariance_sim::sweep::{run_point, Axis, Sweep, SweepError, SweepRow};
use invariance_sim::{Metrics, Scenario};

/// The paper's example shortened to 2 s (the corner is not reached, but the
/// standard law corrects and switches from 1 s on).
fn paper(sampling_interval: &str, gamma: &str) -> String {
    let text = include_str!("../../../scenarios/paper-fig3.toml");
    text.replace("end_time = 60.0", "end_time = 2.0")
        .replace(
            "sampling_interval = 0.001",
            &format!("sampling_interval = {sampling_interval}"),
        )
        .replace("gamma = -18.0", &format!("gamma = {gamma}"))
        .replace("duration = 60.0", "duration = 4.0")
}

/// The metrics without the controller times, which differ from run to run.
fn deterministic(m: &Metrics) -> Metrics {
    Metrics {
        step_time_median_s: 0.0,
        step_time_p99_s: 0.0,
        step_time_p999_s: 0.0,
        step_time_max_s: 0.0,
        ..m.clone()
    }
}

fn metrics(row: &SweepRow) -> Metrics {
    deterministic(row.outcome.as_ref().unwrap())
}

#[test]
fn a_two_point_sweep_gives_the_rows_of_the_two_single_runs() {
    let axes = [Axis::parse("sampling_interval=0.001,0.002").unwrap()];
    let sweep = Sweep::from_toml(&paper("0.001", "-18.0"), "paper.toml", &axes).unwrap();
    let rows = sweep.run(Some(2), &|_| {}).unwrap();
    assert_eq!(rows.len(), 2 * 3 * 4);
    let mut k = 0;
    for t_a in ["0.001", "0.002"] {
        let single = Scenario::from_toml(&paper(t_a, "-18.0"), "paper.toml").unwrap();
        for variant in single.variants() {
            for law in single.laws() {
                let row = &rows[k];
                k += 1;
                assert_eq!(
                    row.values,
                    vec![("sampling_interval".into(), t_a.parse().unwrap())]
                );
                assert_eq!(
                    (row.variant.as_str(), row.law.as_str()),
                    (variant.name.as_str(), law.name())
                );
                assert_eq!(row.scenario, "paper-fig3");
                let trace = single.run(&variant, law, &mut |_| {}).unwrap();
                assert_eq!(
                    metrics(row),
                    deterministic(&trace.metrics()),
                    "{t_a} {}",
                    row.law
                );
            }
        }
    }
    // The standard law corrects in these 2 s: the rows are not trivially equal.
    assert!(rows
        .iter()
        .any(|r| r.law == "standard" && metrics(r).corrective_steps > 0));
}

#[test]
fn rows_do_not_depend_on_the_number_of_threads_and_one_point_runs_alone() {
    let axes = [
        Axis::parse("gamma=-18,-9").unwrap(),
        Axis::parse("variant.h1.constraint[0].offset=-1.0,-0.98").unwrap(),
    ];
    let text = paper("0.002", "-18.0");
    let sweep = Sweep::from_toml(&text, "paper.toml", &axes)
        .unwrap()
        .with_laws(&["standard".into(), "novel".into()])
        .unwrap();
    let one = sweep.run(Some(1), &|_| {}).unwrap();
    let two = sweep.run(Some(2), &|_| {}).unwrap();
    assert_eq!(one.len(), 4 * 3 * 2);
    for (a, b) in one.iter().zip(&two) {
        assert_eq!(
            (&a.values, &a.variant, &a.law),
            (&b.values, &b.variant, &b.law)
        );
        assert_eq!(metrics(a), metrics(b));
    }
    // The cross product, the last axis fastest.
    let offsets: Vec<f64> = one.iter().step_by(6).map(|r| r.values[1].1).collect();
    assert_eq!(offsets, vec![-1.0, -0.98, -1.0, -0.98]);
    // Changing the offset of h1 changes the h1 rows only.
    let h2: Vec<_> = one
        .iter()
        .filter(|r| r.variant == "h2")
        .map(metrics)
        .collect();
    assert_eq!(h2[0], h2[2]); // same gamma, other offset
    assert_ne!(h2[0], h2[4]); // other gamma
                              // A single run from the text alone (a task on another machine).
    let r = &one[7];
    let alone = run_point(
        &sweep.base_text(),
        "paper.toml",
        &r.values,
        &r.variant,
        &r.law,
    );
    assert_eq!(
        (&alone.values, &alone.variant, &alone.law),
        (&r.values, &r.variant, &r.law)
    );
    assert_eq!(alone.scenario, "paper-fig3");
    assert_eq!(metrics(&alone), metrics(r));
}

#[test]
fn a_point_the_checks_reject_gives_rows_with_its_error() {
    let axes = [Axis::parse("gamma=-18,3").unwrap()];
    let sweep = Sweep::from_toml(&paper("0.002", "-18.0"), "paper.toml", &axes).unwrap();
    let rows = sweep.run(None, &|_| {}).unwrap();
    assert!(rows[..12].iter().all(|r| r.outcome.is_ok()));
    for r in &rows[12..] {
        let e = r.outcome.as_ref().unwrap_err();
        assert!(
            e.contains("paper.toml") && e.contains("`gamma` = 3.0"),
            "{e}"
        );
    }
    // The row serialises flat: values, names, error, metrics of a run that ran.
    let ok = serde_json::to_value(&rows[0]).unwrap();
    assert_eq!(ok["gamma"], -18.0);
    assert_eq!(ok["law"], "unfiltered");
    assert!(ok["error"].is_null() && ok["max_violation"].is_number());
    let bad = serde_json::to_value(&rows[12]).unwrap();
    assert!(bad["error"].is_string() && bad.get("max_violation").is_none());
}

fn setup_error(text: &str, set: &str) -> String {
    let axes = [Axis::parse(set).unwrap()];
    match Sweep::from_toml(text, "paper.toml", &axes) {
        Ok(_) => panic!("accepted {set}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn wrong_keys_fail_before_anything_runs_with_the_file_and_the_key() {
    let text = paper("0.002", "-18.0");
    for (set, expected) in [
        (
            "sampling_intervall=0.001",
            "at sampling_intervall = 0.001: paper.toml: TOML parse error",
        ),
        (
            "sampling_intervall=0.001",
            "unknown field `sampling_intervall`",
        ),
        (
            "plant.mas[0]=1",
            "sweep key `plant.mas[0]`: no field `mas` in plant",
        ),
        (
            "name=1",
            "sweep key `name`: `name` is a string, not a number",
        ),
        (
            "constraint[3].offset=1",
            "index 3 is out of range: `constraint` has 3 entries",
        ),
        (
            "law.cbf_qp.lambda=20",
            "no entry of `law` has the kind or name `cbf_qp`",
        ),
        ("plant.mass[3]=1", "`plant.mass` has 3 entries"),
    ] {
        let e = setup_error(&text, set);
        assert!(
            e.contains("paper.toml") && e.contains(expected),
            "{set}: {e}"
        );
    }
    let e = Sweep::from_toml(&text, "paper.toml", &[])
        .unwrap()
        .with_laws(&["cbf_qp".into()])
        .unwrap_err();
    assert!(matches!(e, SweepError::UnknownLaw { .. }), "{e}");
    assert!(
        e.to_string().contains("unfiltered, standard, euler, novel"),
        "{e}"
    );
}

#[test]
fn a_sweep_table_in_the_file_gives_axes_and_a_single_run_ignores_it() {
    let text = format!(
        "{}\n[sweep]\nsampling_interval = [0.002, 0.004]\nlaw.euler.k = [50, 25]\n",
        paper("0.002", "-18.0")
    );
    assert!(Scenario::from_toml(&text, "paper.toml").is_ok());
    let sweep = Sweep::from_toml(&text, "paper.toml", &[]).unwrap();
    let keys: Vec<&str> = sweep.axes().iter().map(|a| a.key.as_str()).collect();
    assert_eq!(keys, vec!["law.euler.k", "sampling_interval"]);
    assert_eq!(sweep.runs().len(), 4 * 12);
    // A command-line axis replaces the table's axis of the same key.
    let sweep = Sweep::from_toml(
        &text,
        "paper.toml",
        &[Axis::parse("law.euler.k=10").unwrap()],
    )
    .unwrap();
    assert_eq!(sweep.runs().len(), 2 * 12);
    let bad = format!("{}\n[sweep]\ngamma = -18.0\n", paper("0.002", "-18.0"));
    let e = Sweep::from_toml(&bad, "paper.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("must be an array of numbers"), "{e}");
}

#[test]
fn the_pool_has_at_most_one_thread_per_run_and_two_per_core() {
    use invariance_sim::sweep::MAX_THREADS_PER_CORE;
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    // One law on one variant at two points: two runs.
    let one = paper("0.001", "-18.0");
    let small = Sweep::from_toml(&one, "paper.toml", &[Axis::parse("gamma=-18,-9").unwrap()])
        .unwrap()
        .with_laws(&["novel".to_string()])
        .unwrap();
    assert_eq!(small.run_count(), 2 * 3);
    assert_eq!(
        small.threads(Some(100_000)),
        6.min(MAX_THREADS_PER_CORE * cores)
    );
    assert_eq!(small.threads(Some(1)), 1);
    assert_eq!(small.threads(None), 6.min(cores));
    // Many runs: the cores bound the pool.
    let axis = Axis::parse(&format!(
        "gamma={}",
        (1..=100)
            .map(|k| format!("-{k}"))
            .collect::<Vec<_>>()
            .join(",")
    ))
    .unwrap();
    let large = Sweep::from_toml(&one, "paper.toml", &[axis]).unwrap();
    assert_eq!(large.run_count(), 100 * 3 * 4);
    assert_eq!(
        large.threads(Some(100_000)),
        (MAX_THREADS_PER_CORE * cores).min(1200)
    );
    assert_eq!(large.threads(Some(0)), 1);
}

#[test]
fn an_integer_field_the_file_does_not_write_can_be_swept() {
    // paper-fig3 leaves inter_sample_points at its default.
    let text = paper("0.001", "-18.0");
    assert!(!text.contains("inter_sample_points"));
    let axes = [Axis::parse("inter_sample_points=20,40").unwrap()];
    let sweep = Sweep::from_toml(&text, "paper.toml", &axes).unwrap_or_else(|e| panic!("{e}"));
    for n in [20, 40] {
        let values = [("inter_sample_points".to_string(), n as f64)];
        let scenario = sweep.scenario_at(&values).unwrap();
        assert_eq!(scenario.file().inter_sample_points, Some(n));
        assert_eq!(scenario.simulation().unwrap().inter_sample_points, n);
    }
    // A value that is not whole is the schema's type error, naming the field.
    let half = [Axis::parse("inter_sample_points=20.5").unwrap()];
    let e = Sweep::from_toml(&text, "paper.toml", &half)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("inter_sample_points") && e.contains("20.5"),
        "{e}"
    );
}

#[test]
fn tiny_and_huge_values_are_written_short_in_messages() {
    let text = paper("0.001", "-18.0");
    // gamma = -1e-300 is too small in magnitude: the first point fails.
    let axes = [Axis::parse("gamma=-1e-300,-9").unwrap()];
    let e = Sweep::from_toml(&text, "paper.toml", &axes)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("at gamma = -1e-300: "), "{e}");
    assert!(e.len() < 400, "{} characters: {e}", e.len());
    // An integer field given a huge value names it short as well.
    let mut file: toml::Value = toml::from_str("n = 10").unwrap();
    let e = invariance_sim::sweep::set_key(&mut file, "n", 1.5e300).unwrap_err();
    assert!(e.contains("1.5e300 is not a whole number"), "{e}");
}

#[test]
fn a_value_for_a_whole_array_is_refused_and_every_entry_is_said_with_a_star() {
    let text = paper("0.001", "-18.0");
    let scalar = [Axis::parse("plant.mass=10,20").unwrap()];
    let e = Sweep::from_toml(&text, "paper.toml", &scalar)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`plant.mass` is an array of 3 entries: set one, `plant.mass[0]`, or every one, `plant.mass[*]`"),
        "{e}"
    );
    let every = [Axis::parse("plant.mass[*]=10,20").unwrap()];
    let sweep = Sweep::from_toml(&text, "paper.toml", &every).unwrap();
    let scenario = sweep
        .scenario_at(&[("plant.mass[*]".to_string(), 10.0)])
        .unwrap();
    match &scenario.file().plant {
        invariance_sim::scenario::PlantSpec::CartesianRobot(robot) => {
            assert_eq!(robot.mass, [10.0, 10.0, 10.0])
        }
        other => panic!("{other:?}"),
    }
}
