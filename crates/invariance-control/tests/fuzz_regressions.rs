//! Inputs the fuzz targets found (`fuzz/`, `docs/verification.md`), kept as
//! regressions with their exact numbers.

/// Found by fuzzing (`fuzz/seeds/control_step/box-of-width-zero`): the CBF-QP's
/// conditions contradict each other, its least-shortfall command lies inside a box
/// of width zero, and the filter resolved the contradiction again without the box,
/// handing out `(-2.3e-10, 1.5e-5)` for the box `u = 0`. Whatever the limits
/// recompute stays in the box.
#[test]
fn a_contradiction_inside_a_box_of_width_zero_stays_in_the_box() {
    use invariance_control::{CbfQpLaw, ConstraintOutputs, InputLimits, OutputFilter};
    let max = f64::MAX;
    let degrees = [2, 3, 5, 3, 9, 7];
    let gammas = [
        -124.48828125,
        -65.25390625,
        -65.2578125,
        -78.10546875,
        -65.52734375,
        -5.0648498846779064e179,
    ];
    let xi = [
        -9.794447300599487e-71,
        -2.0938719861369005e-277,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        -101.37109375,
        -101.37109375,
        -101.37109375,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        max,
        -26.921875,
        -1.5660002641757473e-292,
        -100.0,
        -78.60546875,
        -2.0938719861369005e-277,
        max,
    ];
    let a = [
        -0.0,
        -7.40309408957944e-171,
        0.0,
        0.0,
        0.0,
        0.0,
        0.001,
        -65.25390625,
        0.0,
        0.0,
        -1.0,
        7.244556773595544e164,
    ];
    let b = [
        max,
        2.220446049250313e-16,
        0.00021550795611257644,
        0.001,
        max,
        max,
    ];
    let mut outputs = ConstraintOutputs::new(2, &degrees, &gammas).unwrap();
    let mut start = 0;
    for i in 0..degrees.len() {
        let r = degrees[i];
        let (row_xi, row_a, row_b) = outputs.row_mut(i);
        row_xi.copy_from_slice(&xi[start..start + r]);
        row_a.copy_from_slice(&a[2 * i..2 * i + 2]);
        *row_b = b[i];
        start += r;
    }
    let mut filter = OutputFilter::new(outputs, CbfQpLaw::new(f64::EPSILON).unwrap())
        .with_input_limits(InputLimits::new(vec![0.0; 2], vec![0.0; 2]).unwrap())
        .unwrap();
    let u = filter
        .step(&[0.0, 0.0], 4.7679227941265287e-4)
        .unwrap()
        .to_vec();
    assert_eq!(u, [0.0, 0.0]);
    assert!(!filter.report().guarantee_holds());
}
