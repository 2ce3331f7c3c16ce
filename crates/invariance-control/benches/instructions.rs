//! A driver for instruction counts under `valgrind --tool=callgrind`, which are
//! stable on a shared, noisy machine where wall-clock medians are not.
//!
//! `instructions CASE STEPS` sets up CASE (checking its active count like the
//! timed benches) and runs STEPS samples; the instructions of one sample are
//! `(Ir(STEPS) - Ir(0)) / STEPS`. `docs/benchmarks/callgrind.sh` does that for
//! every case. Run without a case (as `cargo bench` does), it takes one sample of
//! every case as a smoke test.
//!
//! Cases: `paper/LAW/STATE` with LAW in `standard`, `euler`, `novel`, `smooth`,
//! `cbf_qp`, `cbf_qp_reused` and STATE in `none`, `one`, `two`, `one_case_b`, `two_case_b`;
//! `chains/LAW/R/M/L` (relative degree R, M inputs, L planes, three active) with
//! LAW in `novel`, `cbf_qp`, `cbf_qp_reused`.

mod common;

use common::{
    checked_filter, integrator_chains, paper_model, paper_samples, paper_samples_case_b, Sample,
    T_A,
};
use invariance_control::{
    CbfQpLaw, ChatteringReductionLaw, ConstraintModel, CorrectiveLaw, EulerLookAheadLaw,
    InvarianceFilter, SmoothBrakingLaw, StandardLaw,
};
use std::hint::black_box;

fn run<M: ConstraintModel, L: CorrectiveLaw>(model: M, law: L, sample: &Sample, steps: usize) {
    let mut filter = checked_filter(model, law, sample);
    for _ in 0..steps {
        black_box(
            filter
                .step(black_box(&sample.x), black_box(&sample.u_no), T_A)
                .expect("valid step")[0],
        );
    }
}

/// The smooth-braking law without the check of the active count: its barrier
/// bound may bind where the sample's count (that of the invariance laws) does not.
fn run_smooth<M: ConstraintModel>(model: M, sample: &Sample, steps: usize) {
    let mut filter =
        InvarianceFilter::new(model, SmoothBrakingLaw::default()).expect("valid filter");
    for _ in 0..steps {
        black_box(
            filter
                .step(black_box(&sample.x), black_box(&sample.u_no), T_A)
                .expect("valid step")[0],
        );
    }
}

fn run_law<M: ConstraintModel>(law: &str, model: M, sample: &Sample, steps: usize) {
    match law {
        "smooth" => run_smooth(model, sample, steps),
        "standard" => run(model, StandardLaw::new(), sample, steps),
        "euler" => run(model, EulerLookAheadLaw::new(), sample, steps),
        "novel" => run(model, ChatteringReductionLaw::new(), sample, steps),
        "cbf_qp" => run(model, CbfQpLaw::default(), sample, steps),
        "cbf_qp_reused" => run(model, CbfQpLaw::default().reusing_solver(), sample, steps),
        _ => panic!("unknown law {law}"),
    }
}

fn run_case(case: &str, steps: usize) {
    let parts: Vec<&str> = case.split('/').collect();
    match parts.as_slice() {
        ["paper", law, state] => {
            let sample = paper_samples()
                .into_iter()
                .chain(paper_samples_case_b())
                .find(|s| s.label == *state)
                .unwrap_or_else(|| panic!("unknown state {state}"));
            run_law(law, paper_model(), &sample, steps);
        }
        ["chains", law, r, m, l] => {
            let parse = |v: &str| v.parse::<usize>().expect("a number");
            let (model, sample) = integrator_chains(parse(r), parse(m), parse(l), 3);
            run_law(law, model, &sample, steps);
        }
        _ => panic!("unknown case {case}"),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [case, steps] if !case.starts_with('-') => {
            run_case(case, steps.parse().expect("STEPS is a number"));
        }
        _ => {
            // Smoke test under `cargo bench`: every case once.
            for law in [
                "standard",
                "euler",
                "novel",
                "smooth",
                "cbf_qp",
                "cbf_qp_reused",
            ] {
                for state in ["none", "one", "two"] {
                    run_case(&format!("paper/{law}/{state}"), 1);
                }
            }
            for law in ["novel", "smooth"] {
                for state in ["one_case_b", "two_case_b"] {
                    run_case(&format!("paper/{law}/{state}"), 1);
                }
            }
            for law in ["novel", "cbf_qp", "cbf_qp_reused"] {
                run_case(&format!("chains/{law}/2/7/64"), 1);
            }
        }
    }
}
