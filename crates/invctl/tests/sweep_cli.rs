//! `invctl sweep` end to end: the files it writes, its errors, and the committed
//! result of the main sweep (`docs/sweeps/paper-fig3-ta.csv`) reproduced.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn invctl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_invctl"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap()
}

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("invctl-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn read_csv(path: &Path) -> Vec<HashMap<String, String>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().clone();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            header
                .iter()
                .map(String::from)
                .zip(r.iter().map(String::from))
                .collect()
        })
        .collect()
}

/// Columns measured in wall-clock time, which no rerun reproduces.
fn is_timing(column: &str) -> bool {
    column == "run_time_s" || column.starts_with("step_time_")
}

#[test]
fn a_two_point_sweep_writes_its_tables_and_figures() {
    let out = out_dir("two");
    let o = out.to_str().unwrap();
    let output = invctl(&[
        "sweep",
        "scenarios/paper-fig3.toml",
        "--set",
        "sampling_interval=0.005,0.01",
        "--laws",
        "standard,novel",
        "--out",
        o,
        "--jobs",
        "2",
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("12 runs (0 failed) on 2 threads"),
        "{stdout}"
    );
    // No progress bar on a stderr that is not a terminal.
    assert!(
        output.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let rows = read_csv(&out.join("sweep.csv"));
    assert_eq!(rows.len(), 2 * 3 * 2);
    assert_eq!(rows[0]["sampling_interval"], "0.005");
    assert_eq!(
        (rows[0]["variant"].as_str(), rows[0]["law"].as_str()),
        ("h1", "standard")
    );
    assert_eq!(rows[11]["sampling_interval"], "0.01");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    let json = json.as_array().unwrap();
    assert_eq!(json.len(), rows.len());
    for (j, r) in json.iter().zip(&rows) {
        let violation: f64 = r["max_violation"].parse().unwrap();
        assert_eq!(j["max_violation"].as_f64().unwrap(), violation);
        assert_eq!(j["switches"].to_string(), r["switches"]);
    }
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    assert!(md.contains("--set sampling_interval=0.005,0.01") && md.contains("12 runs, 0 failed"));
    for stem in ["violation", "switches", "total-variation"] {
        for ext in ["png", "svg"] {
            let file = out.join(format!("{stem}-vs-sampling_interval.{ext}"));
            assert!(
                std::fs::metadata(&file).unwrap().len() > 1000,
                "{}",
                file.display()
            );
        }
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn bad_axes_fail_with_the_key_and_no_backtrace() {
    let out = out_dir("bad");
    let o = out.to_str().unwrap();
    for (set, expected) in [
        ("gamma", "sweep axis `gamma`: expected KEY=V1,V2,..."),
        ("gamma=-18,x", "value `x` is not a number"),
        ("gama=-18", "unknown field `gama`"),
        (
            "constraint[9].offset=1",
            "index 9 is out of range: `constraint` has 3 entries",
        ),
        ("name=3", "`name` is a string, not a number"),
    ] {
        let output = invctl(&[
            "sweep",
            "scenarios/paper-fig3.toml",
            "--set",
            set,
            "--out",
            o,
        ]);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success(), "{set}");
        assert!(stderr.contains(expected), "{set}: {stderr}");
        assert!(
            !stderr.contains("backtrace") && !stderr.contains("panicked"),
            "{stderr}"
        );
    }
    let output = invctl(&[
        "sweep",
        "scenarios/paper-fig3.toml",
        "--laws",
        "smooth",
        "--out",
        o,
    ]);
    assert!(String::from_utf8_lossy(&output.stderr).contains("law `smooth` is not in the scenario"));
    // Nothing ran, nothing was written.
    assert!(!out.join("sweep.csv").exists());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_row_of_the_committed_main_sweep_is_reproduced() {
    let committed = read_csv(&root().join("docs/sweeps/paper-fig3-ta.csv"));
    assert_eq!(committed.len(), 20 * 3 * 4);
    let out = out_dir("regen");
    let o = out.to_str().unwrap();
    let output = invctl(&[
        "sweep",
        "scenarios/paper-fig3.toml",
        "--set",
        "sampling_interval=0.01",
        "--laws",
        "standard,novel",
        "--out",
        o,
        "--no-figures",
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let rows = read_csv(&out.join("sweep.csv"));
    assert_eq!(rows.len(), 6);
    for row in &rows {
        let old = committed
            .iter()
            .find(|c| {
                c["sampling_interval"] == "0.01"
                    && c["variant"] == row["variant"]
                    && c["law"] == row["law"]
            })
            .unwrap();
        // Every column of the committed file (metrics added later are new columns):
        // text and counts exactly, real numbers to 1e-6 relative, since a change of
        // the arithmetic at rounding level (the QR factor of (17), the dense QP)
        // moves the later digits, which case 2b amplifies near a wall.
        for (column, value) in old {
            if is_timing(column) {
                continue;
            }
            let same = match (row[column].parse::<f64>(), value.parse::<f64>()) {
                (Ok(a), Ok(b)) if value.contains(['.', 'e']) => {
                    (a - b).abs() <= 1e-6 * a.abs().max(b.abs())
                }
                _ => &row[column] == value,
            };
            assert!(
                same,
                "{} {} {column}: {} against {value}",
                row["variant"], row["law"], row[column]
            );
        }
    }
    // The standard law violates at T_A = 10 ms, the novel law does not.
    assert!(rows
        .iter()
        .any(|r| r["law"] == "standard" && r["max_violation"] != "0.0"));
    assert!(rows
        .iter()
        .all(|r| r["law"] != "novel" || r["max_violation"] == "0.0"));
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_pool_of_a_hundred_thousand_jobs_starts_one_thread_per_run_at_most() {
    let out = out_dir("jobs");
    let o = out.to_str().unwrap();
    let output = invctl(&[
        "sweep",
        "scenarios/paper-fig3.toml",
        "--set",
        "sampling_interval=0.01",
        "--laws",
        "novel",
        "--out",
        o,
        "--no-figures",
        "--jobs",
        "100000",
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    // 3 runs (one per variant): at most 3 threads, and at most two per core.
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let threads = 3.min(2 * cores);
    assert!(
        stdout.contains(&format!("3 runs (0 failed) on {threads} threads")),
        "{stdout}"
    );
    let help = invctl(&["sweep", "--help"]);
    assert!(
        String::from_utf8_lossy(&help.stdout)
            .contains("never more than runs, nor more than twice the cores"),
        "{}",
        String::from_utf8_lossy(&help.stdout)
    );
    std::fs::remove_dir_all(&out).unwrap();
}
