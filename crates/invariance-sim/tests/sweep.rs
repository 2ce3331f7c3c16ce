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
