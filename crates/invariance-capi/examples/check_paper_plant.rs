//! Checks the log of `examples/c/paper_plant.c` against the Rust library on the
//! same inputs (scripts/test-c runs it):
//!
//! * every command the C program got from `ic_filter_step` is, bit for bit, the
//!   command `InvarianceFilter::step` of the Rust library gives at the logged state
//!   and nominal command (the paper's planes of variant h1 from the shared
//!   fixtures, the novel law), sample after sample;
//! * the C program's nominal command is the simulation crate's impedance law (45)
//!   on its circle reference (SPEC 8) at the logged time and state, and its next
//!   state is the simulation crate's exact step of `M x'' = u`, both to a few
//!   rounding errors (the C program divides by the mass where the simulation
//!   multiplies by an inverse from a Cholesky factor).
//!
//!     cargo run --release -p invariance-capi --example check_paper_plant -- LOG

use std::process::ExitCode;

use invariance_control::{ChatteringReductionLaw, InvarianceFilter};
use invariance_fixtures::paper::{linear_model, Variant, MASS, T_A};
use invariance_sim::nominal::{ExternalForce, Impedance, NominalController};
use invariance_sim::plant::{CartesianRobot, Plant};
use invariance_sim::reference::{Circle, Reference};

/// Relative agreement asked of the nominal command and the plant step: a few
/// rounding errors of the quantities' own scale.
const ROUNDING: f64 = 1e-13;

struct Sample {
    t: f64,
    x: [f64; 6],
    u_nominal: [f64; 3],
    u: [f64; 3],
}

fn parse(line: &str, number: usize) -> Result<Sample, String> {
    let values: Vec<f64> = line
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()
        .map_err(|e| format!("line {number}: {e}"))?;
    if values.len() != 13 {
        return Err(format!(
            "line {number}: expected 13 numbers, got {}",
            values.len()
        ));
    }
    let mut sample = Sample {
        t: values[0],
        x: [0.0; 6],
        u_nominal: [0.0; 3],
        u: [0.0; 3],
    };
    sample.x.copy_from_slice(&values[1..7]);
    sample.u_nominal.copy_from_slice(&values[7..10]);
    sample.u.copy_from_slice(&values[10..13]);
    Ok(sample)
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x - y).abs() <= ROUNDING * (1.0 + x.abs().max(y.abs())))
}

fn run(path: &str) -> Result<usize, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {path}: {e}"))?;
    let samples = text
        .lines()
        .enumerate()
        .map(|(i, line)| parse(line, i + 1))
        .collect::<Result<Vec<_>, _>>()?;
    if samples.is_empty() {
        return Err(format!("{path} holds no sample"));
    }
    let mut filter =
        InvarianceFilter::new(linear_model(Variant::H1), ChatteringReductionLaw::new())
            .map_err(|e| e.to_string())?;
    let circle = Circle::new(vec![0.60, 0.30, 0.0], 0.15, 60.0).map_err(|e| e.to_string())?;
    let mut impedance = Impedance::new(vec![600.0; 3], vec![80.0; 3], ExternalForce::Zero)
        .map_err(|e| e.to_string())?;
    let mut plant = CartesianRobot::diagonal(&[MASS; 3]).map_err(|e| e.to_string())?;
    let (mut position, mut velocity, mut u_nominal) = ([0.0; 3], [0.0; 3], [0.0; 3]);
    let mut next = [0.0; 6];
    for (k, sample) in samples.iter().enumerate() {
        let u = filter
            .step(&sample.x, &sample.u_nominal, T_A)
            .map_err(|e| format!("sample {k}: the Rust filter failed: {e}"))?;
        let same_bits = u
            .iter()
            .zip(&sample.u)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        if !same_bits {
            return Err(format!(
                "sample {k} (t = {}): the C API gave u = {:?}, the Rust library {:?}",
                sample.t, sample.u, u
            ));
        }
        circle.sample(sample.t, &mut position, &mut velocity);
        impedance.command(sample.t, &sample.x, &position, &velocity, &mut u_nominal);
        if !close(&u_nominal, &sample.u_nominal) {
            return Err(format!(
                "sample {k} (t = {}): the C nominal command {:?} is not the impedance law's {:?}",
                sample.t, sample.u_nominal, u_nominal
            ));
        }
        if let Some(following) = samples.get(k + 1) {
            plant
                .step(&sample.x, &sample.u, T_A, &mut next, &mut [])
                .map_err(|e| e.to_string())?;
            if !close(&next, &following.x) {
                return Err(format!(
                    "sample {k}: the C plant stepped to {:?}, the exact step gives {next:?}",
                    following.x
                ));
            }
        }
    }
    Ok(samples.len())
}

fn main() -> ExitCode {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: check_paper_plant LOG");
        return ExitCode::from(2);
    };
    match run(&path) {
        Ok(count) => {
            println!(
                "check_paper_plant: {count} samples: every command of the C API is the Rust \
                 library's to the last bit; nominal commands and plant steps agree with the \
                 simulation crate to {ROUNDING:e} relative"
            );
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("check_paper_plant: {message}");
            ExitCode::FAILURE
        }
    }
}
