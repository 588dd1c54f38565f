//! The grid recurrence in modal form: the same exact discretisation, fewer operations
//! a step (MODEL.md §1.5 "Modal form").
//!
//! Two changes of variables turn `x[k+1] = Phi x[k] + G0 u[k] + G1 u[k+1]` into a cheap
//! one. The shifted state `xi = x - G1 u` removes `u[k+1]`:
//! `xi[k+1] = Phi xi[k] + (Phi G1 + G0) u[k]`. The real modal basis `W` (real and
//! imaginary parts of each complex eigenvector of `A`, and pairs of real eigenvectors
//! for overdamped modes) makes `Phi` block diagonal with 2x2 blocks (a damped rotation,
//! or two decays): `eta = W^-1 xi`, `eta[k+1] = R eta[k] + W^-1 H u[k]`. The objective
//! signals are read from `eta` and `u` directly. Where `W` is ill-conditioned (nearly
//! repeated eigenvalues) the dense form is used instead.

use nalgebra::linalg::Schur;
use nalgebra::{Complex, SMatrix, SVector};

use super::aggregates::SIGNALS;
use super::dynamics::{
    Discretisation, OutputMap, RoadInput, STATES, State, SystemMatrix, read_out,
};

/// Number of 2x2 blocks of `R`.
const BLOCKS: usize = STATES / 2;
/// Largest accepted condition number (Frobenius) of the mode matrix `W`: beyond it the
/// change of basis could cost more than a few digits.
const MAX_CONDITION: f64 = 1e8;
/// Deflation threshold of the Schur iteration that locates the eigenvalues.
const SCHUR_TOLERANCE: f64 = 1e-12;

type ComplexMatrix = SMatrix<Complex<f64>, STATES, STATES>;
type ComplexVector = SVector<Complex<f64>, STATES>;
type Signals = [f64; SIGNALS];

/// The modal recurrence and the maps to and from the physical state.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ModalStep {
    /// Per block `[p, q, r, s]`: `(a, b) -> (p a + q b, r a + s b)`.
    blocks: [[f64; 4]; BLOCKS],
    /// Columns of `W^-1 (Phi G1 + G0)`.
    input: [State; 2],
    /// Columns of `C W` and `C G1`: `signals = C W eta + C G1 u`.
    signal_of_mode: [Signals; STATES],
    signal_of_input: [Signals; 2],
    /// `x = W eta + G1 u` and back.
    modes: SystemMatrix,
    inverse_modes: SystemMatrix,
    g1: SMatrix<f64, STATES, 2>,
}

/// The modal recurrence's coefficients, borrowed.
pub(crate) struct ModalParts<'a> {
    /// Per block `[p, q, r, s]`: `(a, b) -> (p a + q b, r a + s b)`.
    pub blocks: &'a [[f64; 4]; BLOCKS],
    /// Columns of `W^-1 (Phi G1 + G0)`.
    pub input: &'a [State; 2],
    /// Columns of the signals in `eta` and in `u`.
    pub signal_of_mode: &'a [Signals; STATES],
    pub signal_of_input: &'a [Signals; 2],
}

/// One 2x2 block of the real modal form.
#[derive(Clone, Copy, Debug)]
enum EigenBlock {
    /// A complex pair `sigma +- i omega`, basis (real part, imaginary part).
    Oscillatory(Complex<f64>),
    /// Two real eigenvalues, basis their two eigenvectors.
    Decaying(f64, f64),
}

/// The eigenvalues of `A` grouped in 2x2 blocks: complex pairs (the one with positive
/// imaginary part) and real eigenvalues two by two.
fn eigen_blocks(a: &SystemMatrix) -> Option<Vec<EigenBlock>> {
    // A loose deflation threshold is several times faster; the inverse iteration and
    // the Rayleigh quotient of `eigenvector` restore full accuracy.
    let schur = Schur::try_new(*a, SCHUR_TOLERANCE, 10_000)?;
    let eigenvalues = schur.complex_eigenvalues();
    let mut blocks: Vec<_> = eigenvalues
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|&l| EigenBlock::Oscillatory(l))
        .collect();
    let mut real: Vec<f64> = eigenvalues
        .iter()
        .filter(|l| l.im == 0.0)
        .map(|l| l.re)
        .collect();
    real.sort_by(f64::total_cmp);
    blocks.extend(
        real.chunks_exact(2)
            .map(|pair| EigenBlock::Decaying(pair[0], pair[1])),
    );
    // An odd count of real eigenvalues leaves one out of the chunks, hence too few blocks.
    (blocks.len() == BLOCKS).then_some(blocks)
}

/// The eigenvector of `A` for the eigenvalue near `lambda`, by inverse iteration with a
/// shift just off it, and the eigenvalue refined as its Rayleigh quotient.
fn eigenpair(a: &SystemMatrix, lambda: Complex<f64>) -> Option<(ComplexVector, Complex<f64>)> {
    let complex_a: ComplexMatrix = a.map(|v| Complex::new(v, 0.0));
    let shift = lambda * (1.0 + 1e-9);
    let mut shifted = complex_a;
    for i in 0..STATES {
        shifted[(i, i)] -= shift;
    }
    let lu = shifted.lu();
    let mut v = ComplexVector::from_element(Complex::new(1.0, 0.0));
    for _ in 0..3 {
        v = lu.solve(&v)?;
        let norm = v.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        v.unscale_mut(norm);
    }
    let av = complex_a * v;
    let refined = v.dotc(&av);
    let residual = (av - v * refined).norm();
    (residual <= 1e-12 * a.norm()).then_some((v, refined))
}

fn frobenius_condition(w: &SystemMatrix, inverse: &SystemMatrix) -> f64 {
    w.norm() * inverse.norm()
}

impl ModalStep {
    /// The modal form of `step` (the exact discretisation of `x' = A x + B u` over
    /// `h`), or `None` when the modes are not all oscillatory or `W` is ill-conditioned.
    pub fn new(
        a: &SystemMatrix,
        step: &Discretisation,
        outputs: &OutputMap,
        h: f64,
    ) -> Option<Self> {
        let mut modes = SystemMatrix::zeros();
        let mut blocks = [[0.0; 4]; BLOCKS];
        for (m, block) in eigen_blocks(a)?.into_iter().enumerate() {
            let (first, second, matrix) = match block {
                EigenBlock::Oscillatory(estimate) => {
                    let (v, lambda) = eigenpair(a, estimate)?;
                    // A [a b] = [a b] [[sigma, omega], [-omega, sigma]] for v = a + i b.
                    let rho = (lambda.re * h).exp();
                    let (cos, sin) = (rho * (lambda.im * h).cos(), rho * (lambda.im * h).sin());
                    (v.map(|c| c.re), v.map(|c| c.im), [cos, sin, -sin, cos])
                }
                EigenBlock::Decaying(estimate1, estimate2) => {
                    // A real shift keeps the inverse iteration real.
                    let (v1, l1) = eigenpair(a, Complex::new(estimate1, 0.0))?;
                    let (v2, l2) = eigenpair(a, Complex::new(estimate2, 0.0))?;
                    let decays = [(l1.re * h).exp(), 0.0, 0.0, (l2.re * h).exp()];
                    (v1.map(|c| c.re), v2.map(|c| c.re), decays)
                }
            };
            modes.set_column(2 * m, &first);
            modes.set_column(2 * m + 1, &second);
            blocks[m] = matrix;
        }
        let inverse_modes = modes.try_inverse()?;
        let condition = frobenius_condition(&modes, &inverse_modes);
        if condition.is_nan() || condition > MAX_CONDITION {
            return None;
        }
        let (phi, g0, g1) = step.blocks();
        let input_matrix = inverse_modes * (phi * g1 + g0);
        let rows = outputs.signal_rows();
        let (of_mode, of_input) = (rows * modes, rows * g1);
        Some(ModalStep {
            blocks,
            input: std::array::from_fn(|j| std::array::from_fn(|r| input_matrix[(r, j)])),
            signal_of_mode: std::array::from_fn(|j| std::array::from_fn(|i| of_mode[(i, j)])),
            signal_of_input: std::array::from_fn(|j| std::array::from_fn(|i| of_input[(i, j)])),
            modes,
            inverse_modes,
            g1,
        })
    }

    /// `eta[k+1] = R eta[k] + W^-1 H u[k]`, each coordinate `p a + (q b + (j0 u0 + j1
    /// u1))` in fused multiply-adds, as the lanes of [`super::fused::FusedStep`].
    #[inline(always)]
    pub fn step(&self, eta: &State, u: RoadInput) -> State {
        std::array::from_fn(|r| {
            let m = r / 2;
            let [p, q, s, t] = self.blocks[m];
            let (a, b) = (eta[2 * m], eta[2 * m + 1]);
            let input = self.input[0][r].mul_add(u[0], self.input[1][r] * u[1]);
            if r % 2 == 0 {
                p.mul_add(a, q.mul_add(b, input))
            } else {
                t.mul_add(b, s.mul_add(a, input))
            }
        })
    }

    /// The objective signals at a grid point from its modal coordinates and road input.
    #[inline(always)]
    pub fn signals(&self, eta: &State, u: RoadInput) -> Signals {
        let (c, d) = (&self.signal_of_mode, &self.signal_of_input);
        std::array::from_fn(|i| {
            read_out(
                |j| {
                    if j < STATES {
                        c[j][i]
                    } else {
                        d[j - STATES][i]
                    }
                },
                eta,
                u,
            )
        })
    }

    /// The pieces of the recurrence, for [`super::fused::FusedStep`].
    pub fn parts(&self) -> ModalParts<'_> {
        ModalParts {
            blocks: &self.blocks,
            input: &self.input,
            signal_of_mode: &self.signal_of_mode,
            signal_of_input: &self.signal_of_input,
        }
    }

    /// `W^-1`.
    pub fn inverse_modes(&self) -> &SystemMatrix {
        &self.inverse_modes
    }

    /// The mode matrix `W` of `x = W eta + G1 u`.
    pub fn modes(&self) -> &SystemMatrix {
        &self.modes
    }

    /// The input matrix `G1` of `x = W eta + G1 u`.
    pub fn g1(&self) -> &SMatrix<f64, STATES, 2> {
        &self.g1
    }

    /// The physical state `x = W eta + G1 u`.
    pub fn physical_state(&self, eta: &State, u: RoadInput) -> State {
        let x = self.modes * SVector::from(*eta) + self.g1 * SVector::from(u);
        x.into()
    }

    /// The modal coordinates `eta = W^-1 (x - G1 u)`.
    pub fn coordinates(&self, x: &State, u: RoadInput) -> State {
        let eta = self.inverse_modes * (SVector::from(*x) - self.g1 * SVector::from(u));
        eta.into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Parameters;
    use crate::model::dynamics::MechanicalMatrices;

    #[test]
    fn modal_recurrence_follows_the_dense_one() {
        // The second design has an overdamped seat: two real eigenvalues in one block.
        let overdamped_seat = Parameters {
            k_ss: 50_000.0,
            c_ss: 4_000.0,
            ..Parameters::default()
        };
        for p in [Parameters::default(), overdamped_seat] {
            let (a, b) = MechanicalMatrices::new(&p).state_space();
            let dense = Discretisation::new(&a, &b, p.h_internal);
            let outputs = OutputMap::new(&p);
            let modal =
                ModalStep::new(&a, &dense, &outputs, p.h_internal).expect("well-conditioned modes");
            let road = |k: usize| -> RoadInput {
                [
                    0.03 * (k as f64 * 0.011).sin(),
                    0.02 * (k as f64 * 0.007).cos(),
                ]
            };
            let mut x = [0.0; STATES];
            let mut eta = modal.coordinates(&x, road(0));
            let mut worst: f64 = 0.0;
            for k in 0..5000 {
                x = dense.step(&x, road(k), road(k + 1));
                eta = modal.step(&eta, road(k));
                let (expected, got) = (
                    outputs.objective_signals(&x),
                    modal.signals(&eta, road(k + 1)),
                );
                for i in 0..SIGNALS {
                    worst = worst.max((got[i] - expected[i]).abs() / expected[i].abs().max(1e-3));
                }
            }
            assert!(
                worst < 1e-9,
                "largest relative signal difference {worst:.2e}"
            );
            let back = modal.physical_state(&eta, road(5000));
            assert!(
                back.iter()
                    .zip(&x)
                    .all(|(b, x)| (b - x).abs() < 1e-10 * x.abs().max(1e-3))
            );
        }
    }
}
