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
//!
//! The setup needs no matrix exponential: the modes come from [`super::modes`], and the
//! blocks of `R`, `W^-1 G0` and `W^-1 G1` are functions of each block's eigenvalue
//! applied to `W^-1 B` ([`hold`]).

use nalgebra::{Complex, SMatrix, SVector};

use super::aggregates::SIGNALS;
#[cfg(doc)]
use super::dynamics::Discretisation;
use super::dynamics::{
    DOF, InputMatrix, OutputMap, RoadInput, STATES, State, SystemMatrix, dot4, read_out,
};
use super::modes::{BLOCKS, Decomposition, EigenBlock, decompose};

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

/// The two input weights of the exact first-order hold over a step `h` for one
/// eigenvalue `lambda`, `z = lambda h`: the weights of `u[k]` and `u[k+1]`,
/// `int_0^h e^(lambda s) (1 - (h - s)/h) ds = h (phi1(z) - phi2(z))` and
/// `int_0^h e^(lambda s) (h - s)/h ds = h phi2(z)`, with `phi1(z) = (e^z - 1)/z` and
/// `phi2(z) = (e^z - 1 - z)/z^2`. Below `|z| = 1` they are summed as Taylor series (the
/// closed forms cancel there: `phi2` at `z = 1e-3` would lose six digits).
fn hold(lambda: Complex<f64>, h: f64) -> [Complex<f64>; 2] {
    let z = lambda * h;
    let [difference, phi2] = if z.norm() < 1.0 {
        series_weights(z)
    } else {
        closed_weights(z)
    };
    [difference * h, phi2 * h]
}

/// `[phi1(z) - phi2(z), phi2(z)]` as Taylor series, for `|z| <= 1`: `phi2 = sum
/// z^k/(k+2)!`, `phi1 - phi2 = sum z^k (k+1)/(k+2)!`, summed up to the first `k` whose
/// term bound `|z|^k (k+1)/(k+2)!` is below `1e-20` (the first terms are 1/2, and the
/// rest of the tail shrinks by `|z|/(k+3)` a term): 19 terms for `|z| = 1`, 11 for the
/// `|z| ~ 0.07` of a wheel hop over a millisecond.
fn series_weights(z: Complex<f64>) -> [Complex<f64>; 2] {
    let size = z.norm();
    let (mut terms, mut power) = (1, size);
    while terms < 19 && power * (terms + 1) as f64 * INVERSE_FACTORIALS[terms + 2] > 1e-20 {
        power *= size;
        terms += 1;
    }
    let (mut phi2, mut difference) = (Complex::ZERO, Complex::ZERO);
    for k in (0..terms).rev() {
        phi2 = phi2 * z + INVERSE_FACTORIALS[k + 2];
        difference = difference * z + (k + 1) as f64 * INVERSE_FACTORIALS[k + 2];
    }
    [difference, phi2]
}

/// `[phi1(z) - phi2(z), phi2(z)]` from their closed forms, for `|z| >= 1`.
fn closed_weights(z: Complex<f64>) -> [Complex<f64>; 2] {
    let e = z.exp();
    let phi1 = (e - 1.0) / z;
    [((z - 1.0) * e + 1.0) / (z * z), (phi1 - 1.0) / z]
}

/// `1/n!` for `n = 0..21`.
const INVERSE_FACTORIALS: [f64; 21] = {
    let mut table = [1.0; 21];
    let mut factorial = 1.0;
    let mut n = 1;
    while n < table.len() {
        factorial *= n as f64;
        table[n] = 1.0 / factorial;
        n += 1;
    }
    table
};

/// The 2x2 blocks of `R`, of the weight of `u[k]` and of the weight of `u[k+1]` in the
/// real modal basis of one block's eigenvalues.
fn block_holds(block: EigenBlock, h: f64) -> [[f64; 4]; 3] {
    match block {
        EigenBlock::Oscillatory(lambda) => {
            // A [a b] = [a b] [[sigma, omega], [-omega, sigma]] for v = a + i b.
            let rho = (lambda.re * h).exp();
            let (cos, sin) = (rho * (lambda.im * h).cos(), rho * (lambda.im * h).sin());
            let [now, next] = hold(lambda, h);
            [[cos, sin, -sin, cos], pair_block(now), pair_block(next)]
        }
        EigenBlock::Decaying(l1, l2) => {
            let [now1, next1] = hold(Complex::new(l1, 0.0), h);
            let [now2, next2] = hold(Complex::new(l2, 0.0), h);
            [
                [(l1 * h).exp(), 0.0, 0.0, (l2 * h).exp()],
                [now1.re, 0.0, 0.0, now2.re],
                [next1.re, 0.0, 0.0, next2.re],
            ]
        }
    }
}

/// `f(J)` of the real 2x2 block `J` of a complex pair, from `f(lambda)`: the block
/// `[[sigma, omega], [-omega, sigma]]` is `lambda` acting on (real, imaginary) parts.
fn pair_block(f: Complex<f64>) -> [f64; 4] {
    [f.re, f.im, -f.im, f.re]
}

/// `(p a + q b, r a + s b)` for the block `[p, q, r, s]` and the pair `(a, b)`.
fn apply(block: [f64; 4], (a, b): (f64, f64)) -> (f64, f64) {
    let [p, q, r, s] = block;
    (p * a + q * b, r * a + s * b)
}

impl ModalStep {
    /// The modal form of the exact first-order-hold discretisation of
    /// `x' = A x + B u` over `h`, or `None` when a mode is defective or `W` is
    /// ill-conditioned. Everything comes from the eigen-decomposition: with
    /// `beta = W^-1 B`, each 2x2 block of `R = W^-1 Phi W`, of `W^-1 G0` and of `W^-1 G1`
    /// is a function of the block's eigenvalue ([`hold`]), so no matrix exponential is
    /// needed (it agrees with [`Discretisation`]'s to rounding, see the tests).
    /// `masses` is the diagonal of `M` in `A = [[0, I], [-M^-1 K, -M^-1 C]]`, with `K`
    /// and `C` symmetric (see [`super::modes`]).
    pub fn new(
        (a, b, masses): (&SystemMatrix, &InputMatrix, &[f64; DOF]),
        outputs: &OutputMap,
        h: f64,
    ) -> Option<Self> {
        let Decomposition {
            blocks,
            modes,
            inverse_modes,
        } = decompose(a, masses)?;
        // Per block: R, the weight of u[k] and the weight of u[k+1], as 2x2 blocks.
        let holds = blocks.map(|block| block_holds(block, h));
        let beta = inverse_modes * b;
        // W^-1 G1 and W^-1 (Phi G1 + G0) = R W^-1 G1 + W^-1 G0, block by block.
        let mut modal_g1 = InputMatrix::zeros();
        let mut input = [[0.0; STATES]; 2];
        for (m, [rotation, now, next]) in holds.iter().enumerate() {
            for j in 0..2 {
                let pair = (beta[(2 * m, j)], beta[(2 * m + 1, j)]);
                let (g1a, g1b) = apply(*next, pair);
                let (g0a, g0b) = apply(*now, pair);
                let (ra, rb) = apply(*rotation, (g1a, g1b));
                (modal_g1[(2 * m, j)], modal_g1[(2 * m + 1, j)]) = (g1a, g1b);
                (input[j][2 * m], input[j][2 * m + 1]) = (ra + g0a, rb + g0b);
            }
        }
        let g1 = modes * modal_g1;
        let rows = outputs.signal_rows();
        let (of_mode, of_input) = (rows * modes, rows * g1);
        Some(ModalStep {
            blocks: holds.map(|[rotation, _, _]| rotation),
            input,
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
            let input = [self.input[0][r], self.input[1][r]];
            if r % 2 == 0 {
                dot4([p, q, input[0], input[1]], [a, b, u[0], u[1]])
            } else {
                dot4([t, s, input[0], input[1]], [b, a, u[0], u[1]])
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
    use crate::model::dynamics::tests::overdamped_seat;
    use crate::model::dynamics::{Discretisation, MechanicalMatrices};

    /// A road that excites every mode.
    fn road(k: usize) -> RoadInput {
        [
            0.03 * (k as f64 * 0.011).sin(),
            0.02 * (k as f64 * 0.007).cos(),
        ]
    }

    /// The largest relative difference of the objective signals between the modal
    /// recurrence and the dense one over 5000 steps, after checking that the physical
    /// states agree at the end.
    fn largest_signal_difference(modal: &ModalStep, dense: &Discretisation, p: &Parameters) -> f64 {
        let outputs = OutputMap::new(p);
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
        let back = modal.physical_state(&eta, road(5000));
        assert!(
            back.iter()
                .zip(&x)
                .all(|(b, x)| (b - x).abs() < 1e-10 * x.abs().max(1e-3)),
            "{back:?} vs {x:?}"
        );
        worst
    }

    #[test]
    fn modal_recurrence_follows_the_dense_one() {
        for p in [Parameters::default(), overdamped_seat()] {
            let mechanics = MechanicalMatrices::new(&p);
            let (a, b) = mechanics.state_space();
            let dense = Discretisation::new(&a, &b, p.h_internal);
            let outputs = OutputMap::new(&p);
            let modal = ModalStep::new((&a, &b, &mechanics.masses()), &outputs, p.h_internal)
                .expect("well-conditioned modes");
            let worst = largest_signal_difference(&modal, &dense, &p);
            assert!(
                worst < 1e-9,
                "largest relative signal difference {worst:.2e}"
            );
        }
    }

    /// `x' = A x + B u` of five unit masses on springs `k` with dampers `c`, uncoupled.
    fn uncoupled_oscillators(k: [f64; DOF], c: [f64; DOF]) -> (SystemMatrix, InputMatrix) {
        let mut a = SystemMatrix::zeros();
        for i in 0..DOF {
            a[(i, DOF + i)] = 1.0;
            a[(DOF + i, i)] = -k[i];
            a[(DOF + i, DOF + i)] = -c[i];
        }
        let b = InputMatrix::from_fn(|r, j| {
            if r >= DOF {
                k[r - DOF] / (1.0 + j as f64)
            } else {
                0.0
            }
        });
        (a, b)
    }

    #[test]
    fn a_critically_damped_mode_falls_back_to_the_dense_form() {
        let k = [100.0, 400.0, 900.0, 1600.0, 2500.0];
        let light = k.map(|k: f64| 0.2 * k.sqrt());
        let critical = [2.0 * 10.0, light[1], light[2], light[3], light[4]];
        let p = Parameters::default();
        let outputs = OutputMap::new(&p);
        // A double eigenvalue with one eigenvector (a Jordan block): no modal basis.
        let (a, b) = uncoupled_oscillators(k, critical);
        assert_eq!(
            ModalStep::new((&a, &b, &[1.0; DOF]), &outputs, p.h_internal),
            None
        );
        // 0.1 % above critical damping: two real eigenvalues 9 % apart, a usable basis
        // that gives the dense recurrence's numbers; 0.1 % below: a slow rotation.
        for factor in [1.001, 0.999] {
            let near = [critical[0] * factor, light[1], light[2], light[3], light[4]];
            let (a, b) = uncoupled_oscillators(k, near);
            let modal = ModalStep::new((&a, &b, &[1.0; DOF]), &outputs, p.h_internal)
                .expect("distinct eigenvalues");
            let dense = Discretisation::new(&a, &b, p.h_internal);
            let worst = largest_signal_difference(&modal, &dense, &p);
            assert!(
                worst < 1e-9,
                "largest relative signal difference {worst:.2e} at {factor}"
            );
        }
    }

    /// The real 2x2 block of `block` as a matrix: `J` of a pair, the diagonal of two
    /// real eigenvalues.
    fn real_block(block: EigenBlock) -> [[f64; 2]; 2] {
        match block {
            EigenBlock::Oscillatory(l) => [[l.re, l.im], [-l.im, l.re]],
            EigenBlock::Decaying(l1, l2) => [[l1, 0.0], [0.0, l2]],
        }
    }

    #[test]
    fn closed_form_holds_match_the_matrix_exponential() {
        let h = 1e-3;
        let blocks = [
            // A wheel-hop-like mode, and one with |lambda h| > 1 (the closed forms).
            EigenBlock::Oscillatory(Complex::new(-15.8, 66.6)),
            EigenBlock::Oscillatory(Complex::new(-3000.0, 2000.0)),
            // An overdamped seat, and two near-critical blocks: a pair rotating 1e-6 of
            // its decay rate, and two decays 1e-7 apart.
            EigenBlock::Decaying(-50.0, -12.0),
            EigenBlock::Oscillatory(Complex::new(-20.0, 2e-5)),
            EigenBlock::Decaying(-30.0, -30.0 * (1.0 + 1e-7)),
        ];
        let mut a = SystemMatrix::zeros();
        for (m, block) in blocks.iter().enumerate() {
            for (i, row) in real_block(*block).iter().enumerate() {
                for (j, value) in row.iter().enumerate() {
                    a[(2 * m + i, 2 * m + j)] = *value;
                }
            }
        }
        let b = InputMatrix::from_fn(|r, j| (1.0 + r as f64).sin() + j as f64);
        let (phi, g0, g1) = Discretisation::new(&a, &b, h).blocks();
        for (m, block) in blocks.into_iter().enumerate() {
            let [rotation, now, next] = block_holds(block, h);
            let exact = [
                phi[(2 * m, 2 * m)],
                phi[(2 * m, 2 * m + 1)],
                phi[(2 * m + 1, 2 * m)],
                phi[(2 * m + 1, 2 * m + 1)],
            ];
            let scale = exact.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
            for (e, x) in rotation.iter().zip(exact) {
                assert!(
                    (e - x).abs() <= 1e-14 * scale,
                    "Phi of {block:?}: {rotation:?} vs {exact:?}"
                );
            }
            for (name, weight, exact) in [("G0", now, &g0), ("G1", next, &g1)] {
                for j in 0..2 {
                    let got = apply(weight, (b[(2 * m, j)], b[(2 * m + 1, j)]));
                    let want = (exact[(2 * m, j)], exact[(2 * m + 1, j)]);
                    let scale = want.0.abs().max(want.1.abs());
                    assert!(
                        (got.0 - want.0).abs() <= 1e-13 * scale
                            && (got.1 - want.1).abs() <= 1e-13 * scale,
                        "{name} column {j} of {block:?}: {got:?} vs {want:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_series_and_the_closed_forms_meet_at_the_switch() {
        // At |z| = 1 (where `hold` switches) and a little below, at several angles, both
        // branches are accurate, so they agree.
        for radius in [0.7, 1.0] {
            for angle in [0.0, 0.5, 1.5, 2.5, std::f64::consts::PI] {
                let z = Complex::from_polar(radius, angle);
                let (series, closed) = (series_weights(z), closed_weights(z));
                for (s, c) in series.iter().zip(&closed) {
                    assert!(
                        (s - c).norm() <= 1e-14 * c.norm(),
                        "{series:?} vs {closed:?} at {z}"
                    );
                }
            }
        }
    }
}
