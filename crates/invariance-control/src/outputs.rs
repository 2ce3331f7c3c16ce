//! The problem description every law reads: per constraint `i`, its output state
//! `xi_i = (y_i, ..., y_i^(r_i - 1))`, the row `a_i(x)` and the scalar `b_i(x)` of the
//! pseudo input `z_i = a_i^T u + b_i` (SPEC 1, equation (8)), and its controller
//! parameter `gamma_i < 0`.
//!
//! A [`crate::ConstraintModel`] fills a [`ConstraintOutputs`] from the plant state at
//! every sample; a user with their own derivatives can also fill it directly and run
//! a law on it through [`crate::OutputFilter`].

use crate::error::Error;
use crate::polynomial::MAX_RELATIVE_DEGREE;

/// Evaluated constraint outputs at one sample: buffers sized once, refilled in place.
#[derive(Clone, Debug)]
pub struct ConstraintOutputs {
    input_dim: usize,
    relative_degree: Vec<usize>,
    /// `offset[i]..offset[i+1]` is the slice of `xi` belonging to constraint `i`.
    offset: Vec<usize>,
    gamma: Vec<f64>,
    xi: Vec<f64>,
    /// Rows `a_i^T`, row-major, `len() x input_dim`.
    a: Vec<f64>,
    b: Vec<f64>,
}

impl ConstraintOutputs {
    /// Buffers for constraints of the given relative degrees and parameters `gamma`,
    /// on a plant with `input_dim` inputs. All values start at zero.
    ///
    /// # Errors
    /// [`Error::Empty`] without constraints or inputs, [`Error::DimensionMismatch`]
    /// when the two slices differ in length, [`Error::InvalidRelativeDegree`] outside
    /// `1..=MAX_RELATIVE_DEGREE`, [`Error::InvalidGamma`] unless `gamma_i < 0` finite.
    pub fn new(
        input_dim: usize,
        relative_degrees: &[usize],
        gammas: &[f64],
    ) -> Result<Self, Error> {
        if input_dim == 0 {
            return Err(Error::Empty { what: "input" });
        }
        if relative_degrees.is_empty() {
            return Err(Error::Empty {
                what: "constraint set",
            });
        }
        if gammas.len() != relative_degrees.len() {
            return Err(Error::DimensionMismatch {
                what: "gammas",
                expected: relative_degrees.len(),
                got: gammas.len(),
            });
        }
        let mut offset = Vec::with_capacity(relative_degrees.len() + 1);
        offset.push(0);
        for (constraint, (&r, &gamma)) in relative_degrees.iter().zip(gammas).enumerate() {
            if r == 0 || r > MAX_RELATIVE_DEGREE {
                return Err(Error::InvalidRelativeDegree {
                    constraint,
                    relative_degree: r,
                    max: MAX_RELATIVE_DEGREE,
                });
            }
            check_gamma(constraint, gamma)?;
            offset.push(offset[constraint] + r);
        }
        let l = relative_degrees.len();
        Ok(Self {
            input_dim,
            relative_degree: relative_degrees.to_vec(),
            xi: vec![0.0; offset[l]],
            offset,
            gamma: gammas.to_vec(),
            a: vec![0.0; l * input_dim],
            b: vec![0.0; l],
        })
    }

    /// Number of constraints `l`.
    pub fn len(&self) -> usize {
        self.relative_degree.len()
    }

    /// Always false: a constraint set has at least one constraint.
    pub fn is_empty(&self) -> bool {
        self.relative_degree.is_empty()
    }

    /// Number of plant inputs `m`.
    pub fn input_dim(&self) -> usize {
        self.input_dim
    }

    /// Relative degree `r_i` of constraint `i`.
    pub fn relative_degree(&self, i: usize) -> usize {
        self.relative_degree[i]
    }

    /// All relative degrees.
    pub fn relative_degrees(&self) -> &[usize] {
        &self.relative_degree
    }

    /// Controller parameter `gamma_i < 0`.
    #[inline]
    pub fn gamma(&self, i: usize) -> f64 {
        self.gamma[i]
    }

    /// All controller parameters.
    pub fn gammas(&self) -> &[f64] {
        &self.gamma
    }

    /// Replaces `gamma_i`.
    ///
    /// # Errors
    /// [`Error::InvalidGamma`] as [`check_gamma`]; [`Error::DimensionMismatch`] for
    /// an index out of range.
    pub fn set_gamma(&mut self, i: usize, gamma: f64) -> Result<(), Error> {
        if i >= self.gamma.len() {
            return Err(Error::DimensionMismatch {
                what: "constraint index",
                expected: self.gamma.len(),
                got: i,
            });
        }
        check_gamma(i, gamma)?;
        self.gamma[i] = gamma;
        Ok(())
    }

    /// Output state `xi_i` (length `r_i`).
    #[inline]
    pub fn xi(&self, i: usize) -> &[f64] {
        &self.xi[self.offset[i]..self.offset[i + 1]]
    }

    /// Row `a_i^T` of the pseudo input (length `m`).
    #[inline]
    pub fn a(&self, i: usize) -> &[f64] {
        &self.a[i * self.input_dim..(i + 1) * self.input_dim]
    }

    /// Drift term `b_i` of the pseudo input.
    #[inline]
    pub fn b(&self, i: usize) -> f64 {
        self.b[i]
    }

    /// Mutable access to every `(xi_i, a_i, b_i)` in the order of the constraints,
    /// for models that fill all of them: one pass with no index to check per row.
    pub fn rows_mut(&mut self) -> impl Iterator<Item = (&mut [f64], &mut [f64], &mut f64)> {
        let mut xi = self.xi.as_mut_slice();
        self.relative_degree
            .iter()
            .zip(self.a.chunks_exact_mut(self.input_dim))
            .zip(self.b.iter_mut())
            .map(move |((&r, a), b)| {
                // `xi` holds the relative degrees' sum of entries (`new`).
                let (row, rest) = std::mem::take(&mut xi)
                    .split_at_mut_checked(r)
                    .unwrap_or_default();
                xi = rest;
                (row, a, b)
            })
    }

    /// Mutable access to `(xi_i, a_i, b_i)`, for models that fill the buffers.
    #[inline]
    pub fn row_mut(&mut self, i: usize) -> (&mut [f64], &mut [f64], &mut f64) {
        let m = self.input_dim;
        (
            &mut self.xi[self.offset[i]..self.offset[i + 1]],
            &mut self.a[i * m..(i + 1) * m],
            &mut self.b[i],
        )
    }

    /// The flat buffers `(xi, a, b)`: output states in constraint order, rows
    /// row-major, drift terms.
    pub(crate) fn buffers_mut(&mut self) -> (&mut [f64], &mut [f64], &mut [f64]) {
        (&mut self.xi, &mut self.a, &mut self.b)
    }

    /// Copies the values (`xi`, `a`, `b`, `gamma`) of `other`, a set of the same
    /// layout, without allocating.
    pub(crate) fn copy_values_from(&mut self, other: &ConstraintOutputs) {
        self.xi.copy_from_slice(&other.xi);
        self.a.copy_from_slice(&other.a);
        self.b.copy_from_slice(&other.b);
        self.gamma.copy_from_slice(&other.gamma);
    }

    /// Checks that these buffers were made for constraints of the given relative
    /// degrees on a plant with `input_dim` inputs: the check every model makes
    /// before filling them.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`].
    pub fn check_layout(&self, relative_degrees: &[usize], input_dim: usize) -> Result<(), Error> {
        if self.len() != relative_degrees.len() {
            return Err(Error::DimensionMismatch {
                what: "outputs: constraint count",
                expected: relative_degrees.len(),
                got: self.len(),
            });
        }
        if self.input_dim != input_dim {
            return Err(Error::DimensionMismatch {
                what: "outputs: input dimension",
                expected: input_dim,
                got: self.input_dim,
            });
        }
        match self
            .relative_degree
            .iter()
            .zip(relative_degrees)
            .position(|(a, b)| a != b)
        {
            Some(i) => Err(Error::DimensionMismatch {
                what: "outputs: relative degree",
                expected: relative_degrees[i],
                got: self.relative_degree[i],
            }),
            None => Ok(()),
        }
    }

    /// The pseudo input `z_i = a_i^T u + b_i` (8).
    #[inline]
    pub fn pseudo_input(&self, i: usize, u: &[f64]) -> f64 {
        dot(self.a(i), u) + self.b[i]
    }

    /// Every pseudo input `z_i = a_i u + b_i` into `z`, each bit for bit the value
    /// of [`Self::pseudo_input`]: the rounds of (28) and the start of a sample
    /// need all of them, and one pass over the rows costs a fraction of one call
    /// per row.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] if `u` is not of length `m` or `z` not of
    /// length `l`.
    pub fn pseudo_inputs(&self, u: &[f64], z: &mut [f64]) -> Result<(), Error> {
        if u.len() != self.input_dim {
            return Err(Error::DimensionMismatch {
                what: "u",
                expected: self.input_dim,
                got: u.len(),
            });
        }
        if z.len() != self.len() {
            return Err(Error::DimensionMismatch {
                what: "pseudo inputs",
                expected: self.len(),
                got: z.len(),
            });
        }
        // A row length known at compile time unrolls the sum and keeps `u` in
        // registers; the order of the sum is the one of `dot`.
        match *u {
            [u0] => self.pseudo_inputs_of(&[u0], z),
            [u0, u1] => self.pseudo_inputs_of(&[u0, u1], z),
            [u0, u1, u2] => self.pseudo_inputs_of(&[u0, u1, u2], z),
            [u0, u1, u2, u3] => self.pseudo_inputs_of(&[u0, u1, u2, u3], z),
            [u0, u1, u2, u3, u4] => self.pseudo_inputs_of(&[u0, u1, u2, u3, u4], z),
            [u0, u1, u2, u3, u4, u5] => self.pseudo_inputs_of(&[u0, u1, u2, u3, u4, u5], z),
            [u0, u1, u2, u3, u4, u5, u6] => {
                self.pseudo_inputs_of(&[u0, u1, u2, u3, u4, u5, u6], z);
            }
            _ => {
                for ((z, a), b) in z.iter_mut().zip(self.a.chunks_exact(u.len())).zip(&self.b) {
                    *z = dot(a, u) + b;
                }
            }
        }
        Ok(())
    }

    fn pseudo_inputs_of<const M: usize>(&self, u: &[f64; M], z: &mut [f64]) {
        for ((z, a), b) in z.iter_mut().zip(self.a.chunks_exact(M)).zip(&self.b) {
            if let Ok(a) = <&[f64; M]>::try_from(a) {
                *z = dot(a, u) + b;
            }
        }
    }

    /// Checks every stored value is finite.
    ///
    /// # Errors
    /// [`Error::NonFiniteModel`] naming the constraint and the quantity.
    pub fn validate(&self) -> Result<(), Error> {
        // One pass over the flat buffers; only a failure pays for locating it.
        if all_finite(&self.xi) && all_finite(&self.a) && all_finite(&self.b) {
            return Ok(());
        }
        for i in 0..self.len() {
            let what = if !all_finite(self.xi(i)) {
                "xi"
            } else if !all_finite(self.a(i)) {
                "a"
            } else if !self.b[i].is_finite() {
                "b"
            } else {
                continue;
            };
            return Err(Error::NonFiniteModel {
                constraint: i,
                what,
            });
        }
        Ok(())
    }
}

/// Smallest admissible `|gamma|`. The controller parameter is the braking the
/// plant can always give on the output (its unit is that of `y^(r)`); with
/// `|gamma|` this small the invariance function `Phi(xi, gamma)` overflows for any
/// rounding-size velocity (`y'^2 / (2 gamma)` at `r = 2`), case 1 then brakes with
/// practically nothing, and a law can drift through a boundary: measured on the
/// paper's example (`paper-fig3`, variant `h3`), `gamma = -1e-300` crossed by
/// 1.2 cm, while the novel law kept zero violation in every variant at `gamma` =
/// `-1e-12`, `-1e-6`, `-18` and `-1e8`.
pub const MIN_GAMMA_MAGNITUDE: f64 = 1e-12;

/// Checks a controller parameter: finite and `gamma <= -MIN_GAMMA_MAGNITUDE`. The
/// one check of `gamma` that every model, the outputs and the scenario files use.
///
/// # Errors
/// [`Error::InvalidGamma`] naming the constraint.
pub fn check_gamma(constraint: usize, gamma: f64) -> Result<(), Error> {
    if gamma <= -MIN_GAMMA_MAGNITUDE && gamma.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidGamma { constraint, gamma })
    }
}

/// Checks a slice's length and finiteness: the validation every entry point shares.
///
/// # Errors
/// [`Error::DimensionMismatch`] or [`Error::NonFinite`].
pub fn check_vector(what: &'static str, v: &[f64], expected: usize) -> Result<(), Error> {
    if v.len() != expected {
        return Err(Error::DimensionMismatch {
            what,
            expected,
            got: v.len(),
        });
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(Error::NonFinite {
            what,
            index,
            value: v[index],
        }),
        None => Ok(()),
    }
}

/// Checks `T_A > 0` and finite.
///
/// # Errors
/// [`Error::InvalidSamplingInterval`].
pub fn check_sampling_interval(sampling_interval: f64) -> Result<(), Error> {
    if sampling_interval > 0.0 && sampling_interval.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidSamplingInterval { sampling_interval })
    }
}

#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn all_finite(v: &[f64]) -> bool {
    // `x * 0` is a signed zero for finite `x` and NaN for an infinity or NaN,
    // and NaN survives every sum: four independent sums over the chunks
    // vectorise, and the common case (all finite) has no early exit to take.
    let mut sums = [0.0_f64; 4];
    let chunks = v.chunks_exact(4);
    let rest = chunks.remainder();
    for chunk in chunks {
        for (s, x) in sums.iter_mut().zip(chunk) {
            *s += x * 0.0;
        }
    }
    let rest = rest.iter().fold(0.0, |s, x| s + x * 0.0);
    sums[0] + sums[1] + sums[2] + sums[3] + rest == 0.0
}

#[cfg(test)]
mod tests {
    use super::{all_finite, ConstraintOutputs};
    use crate::error::Error;

    /// Outputs of three constraints of relative degrees 1, 3 and 2 on `m` inputs,
    /// every entry a different value with a long mantissa, so that a change of
    /// the order of a sum shows in the last bits.
    fn outputs_of(m: usize) -> ConstraintOutputs {
        let mut out = ConstraintOutputs::new(m, &[1, 3, 2], &[-1.0, -2.0, -3.0])
            .unwrap_or_else(|e| panic!("{e}"));
        let mut value = 0.1_f64;
        for i in 0..3 {
            let (xi, a, b) = out.row_mut(i);
            for v in xi.iter_mut().chain(a.iter_mut()) {
                value = (value * 7.3 + 0.37).fract() - 0.5;
                *v = value * 1e3_f64.powf(value);
            }
            *b = value / 3.0;
        }
        out
    }

    #[test]
    fn pseudo_inputs_are_bit_for_bit_the_pseudo_input_of_each_row() {
        // Input dimensions 1-7 take the unrolled rows, 8 and 9 the general one.
        for m in 1..=9 {
            let out = outputs_of(m);
            let u: Vec<f64> = (0..m).map(|j| (j as f64 * 0.77).sin() * 13.1).collect();
            let mut z = vec![f64::NAN; 3];
            out.pseudo_inputs(&u, &mut z)
                .unwrap_or_else(|e| panic!("{e}"));
            for (i, z) in z.iter().enumerate() {
                assert_eq!(
                    z.to_bits(),
                    out.pseudo_input(i, &u).to_bits(),
                    "m {m}, row {i}"
                );
            }
        }
    }

    #[test]
    fn pseudo_inputs_refuse_a_command_or_a_buffer_of_the_wrong_length() {
        let out = outputs_of(7);
        let mut z = [0.0; 3];
        assert!(matches!(
            out.pseudo_inputs(&[0.0; 6], &mut z),
            Err(Error::DimensionMismatch {
                what: "u",
                expected: 7,
                got: 6
            })
        ));
        assert!(matches!(
            out.pseudo_inputs(&[0.0; 7], &mut z[..2]),
            Err(Error::DimensionMismatch {
                what: "pseudo inputs",
                expected: 3,
                got: 2
            })
        ));
    }

    #[test]
    fn rows_mut_gives_the_rows_of_row_mut_in_order() {
        let mut out = outputs_of(4);
        let expected: Vec<(Vec<f64>, Vec<f64>, f64)> = (0..3)
            .map(|i| (out.xi(i).to_vec(), out.a(i).to_vec(), out.b(i)))
            .collect();
        let mut seen = 0;
        for ((xi, a, b), (xi_e, a_e, b_e)) in out.rows_mut().zip(&expected) {
            assert_eq!((&*xi, &*a, *b), (xi_e.as_slice(), a_e.as_slice(), *b_e));
            seen += 1;
        }
        assert_eq!(seen, 3);
    }

    #[test]
    fn all_finite_finds_every_non_finite_entry_at_every_position() {
        // Every length around the chunks of four, every position, both
        // infinities and NaN; the extremes of f64 and signed zeros are finite.
        for len in 0..11 {
            let mut v: Vec<f64> = (0..len)
                .map(|k| [f64::MAX, -f64::MAX, -0.0, f64::MIN_POSITIVE, 1.5][k % 5])
                .collect();
            assert!(all_finite(&v), "len {len}");
            for k in 0..len {
                for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
                    let keep = v[k];
                    v[k] = bad;
                    assert!(!all_finite(&v), "len {len}, {bad} at {k}");
                    v[k] = keep;
                }
            }
        }
    }
}
