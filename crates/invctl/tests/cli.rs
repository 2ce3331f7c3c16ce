//! The binary end to end: `invctl run` writes every file of issue 3 for a small
//! scenario, `invctl check` accepts good files and names the mistake in bad ones.

use std::path::{Path, PathBuf};
use std::process::Command;

const SCENARIO: &str = r#"
name = "corner"
sampling_interval = 0.001
end_time = 1.0
gamma = -18.0

[plant]
kind = "cartesian_robot"
mass = [15.0, 15.0, 15.0]

[nominal]
kind = "impedance"
stiffness = [600.0, 600.0, 600.0]
damping = [80.0, 80.0, 80.0]

[reference]
kind = "piecewise_linear"
times = [0.0, 0.5]
positions = [[0.60, 0.30, 0.0], [0.75, 0.45, 0.0]]

[[constraint]]
kind = "plane"
normal = [1.0, 0.0, 0.0]
offset = -0.70

[[variant]]
name = "flat"
[[variant.constraint]]
kind = "plane"
normal = [0.0, 1.0, 0.0]
offset = -0.40

[[law]]
kind = "unfiltered"

[[law]]
kind = "standard"

[[law]]
kind = "novel"
"#;

fn invctl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_invctl"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("invctl-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn run_writes_metrics_summary_csv_and_figures() {
    let dir = scratch("run");
    let scenario = write(&dir, "corner.toml", SCENARIO);
    let out = dir.join("results");
    let status = invctl()
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let runs = json.as_array().unwrap();
    assert_eq!(runs.len(), 3);
    for key in [
        "scenario",
        "variant",
        "law",
        "max_violation",
        "corrective_steps",
        "switches",
        "total_variation_u",
        "max_command_jump",
        "rms_tracking",
        "step_time_median_s",
        "step_time_p99_s",
    ] {
        assert!(runs.iter().all(|r| r.get(key).is_some()), "missing {key}");
    }
    assert_eq!(runs[2]["law"], "novel");
    assert_eq!(runs[2]["variant"], "flat");
    // The reference leaves through the corner: the nominal run violates, the
    // novel law does not.
    assert!(runs[0]["max_violation"].as_f64().unwrap() > 0.01);
    assert!(runs[2]["max_violation"].as_f64().unwrap() <= 1e-12);

    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert_eq!(
        summary
            .lines()
            .filter(|l| l.starts_with("| corner"))
            .count(),
        3
    );

    let csv = std::fs::read_to_string(out.join("flat-novel.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("t,q1,q2,q3,dq1,dq2,dq3,y_des1,y_des2,y_des3,u_no1"));
    assert!(header.contains(",active,solution,case1,case2,h1,h2,h1_inter_max,h2_inter_max"));
    assert_eq!(lines.count(), 1001);

    for stem in ["flat-trajectory", "flat-corner", "flat-force", "fig3"] {
        for ext in ["png", "svg"] {
            let file = out.join(format!("{stem}.{ext}"));
            let size = std::fs::metadata(&file).map(|m| m.len()).unwrap_or(0);
            assert!(size > 1000, "{} has {size} bytes", file.display());
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn check_accepts_the_paper_scenario_and_names_the_mistake_in_a_bad_file() {
    let paper = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper-fig3.toml"
    );
    let ok = invctl().args(["check", paper]).output().unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(String::from_utf8_lossy(&ok.stdout).contains("3 variants x 4 laws"));

    let dir = scratch("check");
    let bad = write(
        &dir,
        "bad.toml",
        &SCENARIO.replace("end_time = 1.0", "end_time = -1.0"),
    );
    let out = invctl()
        .args(["check", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("bad.toml") && stderr.contains("end_time") && stderr.contains("-1.0"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_user_error_prints_its_message_and_no_backtrace_even_with_rust_backtrace_set() {
    let dir = scratch("trace-env");
    let bad = write(
        &dir,
        "bad.toml",
        &SCENARIO.replace("end_time = 1.0", "end_time = -1.0"),
    );
    let missing = dir.join("missing.toml");
    for args in [
        vec!["check", bad.to_str().unwrap()],
        vec![
            "run",
            missing.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ],
    ] {
        let out = invctl()
            .args(&args)
            .env("RUST_BACKTRACE", "1")
            .env("RUST_LIB_BACKTRACE", "1")
            .output()
            .unwrap();
        assert!(!out.status.success());
        assert_eq!(out.status.code(), Some(1));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.starts_with("error: "), "{stderr}");
        assert!(
            !stderr.to_lowercase().contains("backtrace"),
            "{args:?} printed a backtrace:\n{stderr}"
        );
    }
    // The cause chain is kept.
    let out = invctl()
        .args([
            "run",
            missing.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("missing.toml") && stderr.contains("cannot read"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn check_rejects_what_the_first_samples_of_a_run_would_reject() {
    let dir = scratch("dry-run");
    // A normal of 1e308 made the standard law fail at the first sample while
    // (17) went through the Gram matrix; through the QR factor of the active
    // rows the run goes through with finite commands, and the dry run accepts
    // what the run accepts.
    let huge = write(
        &dir,
        "overflow.toml",
        &SCENARIO.replace("normal = [1.0, 0.0, 0.0]", "normal = [1e308, 0.0, 0.0]"),
    );
    let out = invctl()
        .args(["check", huge.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for (name, text, expected) in [
        (
            "stiff.toml",
            SCENARIO.replace(
                "stiffness = [600.0, 600.0, 600.0]",
                "stiffness = [1e300, 1e300, 1e300]",
            ),
            "not finite",
        ),
        (
            "light.toml",
            SCENARIO.replace(
                "mass = [15.0, 15.0, 15.0]",
                "mass = [1e-300, 1e-300, 1e-300]",
            ),
            "plant state is not finite",
        ),
    ] {
        let file = write(&dir, name, &text);
        let out = invctl()
            .args(["check", file.to_str().unwrap()])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name} accepted");
        assert!(
            stderr.contains(name) && stderr.contains("variant `flat`") && stderr.contains(expected),
            "{stderr}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The integrator-chain scenarios: relative degree `r` of the plane `x <= 1`.
/// Every filter keeps the bound to within 5 mm (measured at most 2.7 mm, the
/// standard law at r = 1) while the unfiltered loop crosses
/// it by 1 (the nominal target is `x = 2`); at `r = 3` the novel law switches far
/// more often than the standard law (measured 679 against 22).
#[test]
fn the_integrator_chain_scenarios_run_and_the_filters_hold_the_bound() {
    let dir = scratch("chains");
    for r in 1..=4 {
        let file = format!(
            "{}/../../scenarios/chain-r{r}.toml",
            env!("CARGO_MANIFEST_DIR")
        );
        let out = dir.join(format!("r{r}"));
        let status = invctl()
            .args([
                "run",
                &file,
                "--out",
                out.to_str().unwrap(),
                "--no-csv",
                "--no-figures",
                "-q",
            ])
            .output()
            .unwrap();
        assert!(
            status.status.success(),
            "{}",
            String::from_utf8_lossy(&status.stderr)
        );
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap())
                .unwrap();
        let runs = json.as_array().unwrap();
        let get = |law: &str, key: &str| {
            runs.iter().find(|run| run["law"] == law).unwrap()[key]
                .as_f64()
                .unwrap()
        };
        assert!(get("unfiltered", "max_violation") > 0.9, "r = {r}");
        for law in ["standard", "euler", "novel", "cbf_qp"] {
            assert!(get(law, "max_violation") < 5e-3, "r = {r}, {law}");
        }
        if r == 3 {
            assert!(get("novel", "switches") > 10.0 * get("standard", "switches"));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
