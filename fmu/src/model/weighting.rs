//! The frequency weighting W_k of ISO 2631-1:1997 (Annex A) for vertical whole-body
//! vibration, with the parameters of ISO 8041, as 8 extra states driven by the seat
//! acceleration, and its exact discretisation together with the vehicle (docs/MEASURES.md).
//!
//! `W_k(s) = H_h(s) H_l(s) H_t(s) H_s(s)`, `omega_i = 2 pi f_i`:
//! - high pass `H_h = s^2 / (s^2 + omega_1 s / Q_1 + omega_1^2)`, `f_1 = 0.4 Hz`;
//! - low pass `H_l = omega_2^2 / (s^2 + omega_2 s / Q_1 + omega_2^2)`, `f_2 = 100 Hz`,
//!   both Butterworth, `Q_1 = 1/sqrt(2)`;
//! - acceleration-velocity transition
//!   `H_t = (1 + s/omega_3) / (1 + s/(Q_4 omega_4) + s^2/omega_4^2)`, `f_3 = f_4 = 12.5 Hz`,
//!   `Q_4 = 0.63`;
//! - upward step `H_s = (1 + s/(Q_5 omega_5) + s^2/omega_5^2) /
//!   (1 + s/(Q_6 omega_6) + s^2/omega_6^2) * (omega_5/omega_6)^2`, `f_5 = 2.37 Hz`,
//!   `Q_5 = 0.91`, `f_6 = 3.35 Hz`, `Q_6 = 0.91`: gain `(f_5/f_6)^2` (-6 dB) at low
//!   frequencies and 1 at high ones.
//!
//! Each factor is one second-order section with states `(p, q)`,
//! `p' = omega q`, `q' = -omega p - (omega/Q) q + omega v` (`v` the section's input), so
//! that `p = omega^2 / (s^2 + omega s/Q + omega^2) v` and every entry of the matrix is of
//! the order of `omega`; the section's output is `alpha p + beta q + gamma v`. The four
//! sections in series make a lower block-triangular 8x8 system without feedthrough.
//!
//! The filter is driven by the seat acceleration `a = s . x` of the vehicle (no road
//! feedthrough). Over one step with the road input linear between its ends, the exact
//! update of the filter is read from the exponential of the augmented matrix
//! `[[A, 0, B, 0], [b_w s, A_w, 0, 0], [0, 0, 0, I], [0, 0, 0, 0]] h` (vehicle, filter,
//! road input, input slope), the same first-order hold the vehicle uses: only the filter
//! rows are used, the vehicle keeps its own discretisation bit for bit.

use nalgebra::{Complex, SMatrix, SVector};

use super::dynamics::{INPUTS, InputMatrix, RoadInput, STATES, State, SystemMatrix, dot4};

/// Number of filter states (four second-order sections).
pub(crate) const FILTER_STATES: usize = 8;
/// The filter states `(p, q)` of the high-pass, low-pass, transition and step sections.
pub(crate) type FilterState = [f64; FILTER_STATES];
type FilterMatrix = SMatrix<f64, FILTER_STATES, FILTER_STATES>;

/// ISO 8041 parameters of W_k: frequencies in Hz and quality factors.
pub(crate) const F1: f64 = 0.4;
pub(crate) const F2: f64 = 100.0;
pub(crate) const F3: f64 = 12.5;
pub(crate) const F4: f64 = 12.5;
pub(crate) const Q4: f64 = 0.63;
pub(crate) const F5: f64 = 2.37;
pub(crate) const Q5: f64 = 0.91;
pub(crate) const F6: f64 = 3.35;
pub(crate) const Q6: f64 = 0.91;
/// Quality factor of the band-limiting Butterworth sections.
const Q_BUTTERWORTH: f64 = std::f64::consts::FRAC_1_SQRT_2;

fn omega(f: f64) -> f64 {
    2.0 * std::f64::consts::PI * f
}

/// W_k(s) as the standard writes it: the product of the four factors at complex `s`.
#[cfg(test)]
pub(crate) fn wk_formula(s: Complex<f64>) -> Complex<f64> {
    let one = Complex::new(1.0, 0.0);
    let (w1, w2, w3, w4, w5, w6) = (
        omega(F1),
        omega(F2),
        omega(F3),
        omega(F4),
        omega(F5),
        omega(F6),
    );
    let high_pass = s * s / (s * s + s * (w1 / Q_BUTTERWORTH) + w1 * w1);
    let low_pass = one * (w2 * w2) / (s * s + s * (w2 / Q_BUTTERWORTH) + w2 * w2);
    let transition = (one + s / w3) / (one + s / (Q4 * w4) + s * s / (w4 * w4));
    let step = (one + s / (Q5 * w5) + s * s / (w5 * w5))
        / (one + s / (Q6 * w6) + s * s / (w6 * w6))
        * (w5 * w5 / (w6 * w6));
    high_pass * low_pass * transition * step
}

/// `(b2 s^2 + b1 s + b0) / (s^2 + (omega/Q) s + omega^2)`.
struct Section {
    omega: f64,
    q: f64,
    b2: f64,
    b1: f64,
    b0: f64,
}

/// The four factors of W_k as sections, in the order of the product.
fn sections() -> [Section; 4] {
    let (w1, w2, w3, w4, w5, w6) = (
        omega(F1),
        omega(F2),
        omega(F3),
        omega(F4),
        omega(F5),
        omega(F6),
    );
    [
        Section {
            omega: w1,
            q: Q_BUTTERWORTH,
            b2: 1.0,
            b1: 0.0,
            b0: 0.0,
        },
        Section {
            omega: w2,
            q: Q_BUTTERWORTH,
            b2: 0.0,
            b1: 0.0,
            b0: w2 * w2,
        },
        // omega_4^2 (1 + s/omega_3) / (s^2 + omega_4 s / Q_4 + omega_4^2)
        Section {
            omega: w4,
            q: Q4,
            b2: 0.0,
            b1: w4 * w4 / w3,
            b0: w4 * w4,
        },
        // (s^2 + omega_5 s / Q_5 + omega_5^2) / (s^2 + omega_6 s / Q_6 + omega_6^2)
        Section {
            omega: w6,
            q: Q6,
            b2: 1.0,
            b1: w5 / Q5,
            b0: w5 * w5,
        },
    ]
}

/// The continuous-time filter `w' = A_w w + b_w a`, `a_w = c_w . w`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Realisation {
    pub a: FilterMatrix,
    pub b: SVector<f64, FILTER_STATES>,
    pub c: FilterState,
}

/// The sections in series. `out = r . w + d a` is the output of the chain so far: each
/// section takes it as its input and replaces it by its own output
/// `alpha p + beta q + gamma (r . w + d a)`, with `gamma = b2`,
/// `beta = (b1 - gamma omega / Q) / omega`, `alpha = b0 / omega^2 - gamma`.
pub(crate) fn realisation() -> Realisation {
    let mut a = FilterMatrix::zeros();
    let mut b = SVector::<f64, FILTER_STATES>::zeros();
    let (mut r, mut d) = ([0.0; FILTER_STATES], 1.0);
    for (j, s) in sections().iter().enumerate() {
        let (p, q) = (2 * j, 2 * j + 1);
        a[(p, q)] = s.omega;
        for (k, &rk) in r.iter().enumerate() {
            a[(q, k)] += s.omega * rk;
        }
        a[(q, p)] -= s.omega;
        a[(q, q)] -= s.omega / s.q;
        b[q] = s.omega * d;
        let gamma = s.b2;
        let beta = (s.b1 - gamma * s.omega / s.q) / s.omega;
        let alpha = s.b0 / (s.omega * s.omega) - gamma;
        r = r.map(|rk| gamma * rk);
        r[p] += alpha;
        r[q] += beta;
        d *= gamma;
    }
    debug_assert!(
        d == 0.0,
        "W_k is strictly proper: the low pass has no feedthrough"
    );
    Realisation { a, b, c: r }
}

#[cfg(test)]
impl Realisation {
    /// `c_w (s I - A_w)^-1 b_w` at complex `s`.
    pub fn transfer(&self, s: Complex<f64>) -> Complex<f64> {
        let mut shifted = self.a.map(|v| Complex::new(-v, 0.0));
        for i in 0..FILTER_STATES {
            shifted[(i, i)] += s;
        }
        let rhs = self.b.map(|v| Complex::new(v, 0.0));
        let x = shifted.lu().solve(&rhs).expect("s is not a pole of W_k");
        (0..FILTER_STATES).map(|i| x[i] * self.c[i]).sum()
    }
}

/// Columns of the update: the filter state, the source state, `u[k]`, `u[k+1]`.
const UPDATE_COLUMNS: usize = FILTER_STATES + STATES + 2 * INPUTS;
/// Size of the augmented matrix: source, filter, input, input slope.
const AUGMENTED: usize = STATES + FILTER_STATES + 2 * INPUTS;
type AugmentedMatrix = SMatrix<f64, AUGMENTED, AUGMENTED>;

/// The filter's exact update over one step, driven by the seat acceleration of a source
/// `x' = A x + B u` with `u` linear over the step:
/// `w(h) = F_w w(0) + F_x x(0) + G0 u(0) + G1 u(h)`, stored column-wise
/// `[F_w | F_x | G0 | G1]`. `x` may also be any fixed linear image of the source state
/// (the modal coordinates), see [`FilterStep::in_modal_coordinates`].
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct FilterStep {
    columns: [FilterState; UPDATE_COLUMNS],
    output: FilterState,
}

impl FilterStep {
    /// `seat` is the row of the seat acceleration, `a = seat . x`.
    pub fn new(a: &SystemMatrix, b: &InputMatrix, seat: &State, h: f64) -> Self {
        let filter = realisation();
        let w0 = STATES;
        let u0 = STATES + FILTER_STATES;
        let mut augmented = AugmentedMatrix::zeros();
        augmented
            .fixed_view_mut::<STATES, STATES>(0, 0)
            .copy_from(&(a * h));
        augmented
            .fixed_view_mut::<STATES, INPUTS>(0, u0)
            .copy_from(&(b * h));
        augmented
            .fixed_view_mut::<FILTER_STATES, FILTER_STATES>(w0, w0)
            .copy_from(&(filter.a * h));
        for i in 0..FILTER_STATES {
            for (j, &s) in seat.iter().enumerate() {
                augmented[(w0 + i, j)] = filter.b[i] * s * h;
            }
        }
        for i in 0..INPUTS {
            augmented[(u0 + i, u0 + INPUTS + i)] = h;
        }
        let e = augmented.exp();
        // Augmented column of each update column: w, x, then u0 and u1 from Gamma1, Gamma2.
        let mut columns = [[0.0; FILTER_STATES]; UPDATE_COLUMNS];
        for (c, column) in columns.iter_mut().enumerate() {
            for (r, entry) in column.iter_mut().enumerate() {
                let row = w0 + r;
                *entry = match c {
                    c if c < FILTER_STATES => e[(row, w0 + c)],
                    c if c < FILTER_STATES + STATES => e[(row, c - FILTER_STATES)],
                    c if c < FILTER_STATES + STATES + INPUTS => {
                        let i = c - FILTER_STATES - STATES;
                        e[(row, u0 + i)] - e[(row, u0 + INPUTS + i)] / h
                    }
                    c => e[(row, u0 + INPUTS + (c - FILTER_STATES - STATES - INPUTS))] / h,
                };
            }
        }
        FilterStep {
            columns,
            output: filter.c,
        }
    }

    /// The same update for source coordinates `eta` with `x = W eta + G1 u` (the modal
    /// form of [`super::modal`]): `F_x` becomes `F_x W`, `G0` becomes `G0 + F_x G1`.
    pub fn in_modal_coordinates(&self, modes: &SystemMatrix, g1: &InputMatrix) -> Self {
        let f_x = SMatrix::<f64, FILTER_STATES, STATES>::from_fn(|r, k| {
            self.columns[FILTER_STATES + k][r]
        });
        let (of_modes, of_input) = (f_x * modes, f_x * g1);
        let mut columns = self.columns;
        for (j, column) in columns[FILTER_STATES..FILTER_STATES + STATES]
            .iter_mut()
            .enumerate()
        {
            *column = std::array::from_fn(|r| of_modes[(r, j)]);
        }
        for (i, column) in columns[FILTER_STATES + STATES..FILTER_STATES + STATES + INPUTS]
            .iter_mut()
            .enumerate()
        {
            for (r, entry) in column.iter_mut().enumerate() {
                *entry += of_input[(r, i)];
            }
        }
        FilterStep {
            columns,
            output: self.output,
        }
    }

    /// One step: `F_w w + F_x x + G0 u0 + G1 u1`, as sums of whole columns in a shallow
    /// tree (the row loops vectorise).
    #[inline(always)]
    pub fn step(&self, w: &FilterState, x: &State, u0: RoadInput, u1: RoadInput) -> FilterState {
        let c = &self.columns;
        let source = add(
            &add(
                &add(
                    &pair(&c[8], x[0], &c[9], x[1]),
                    &pair(&c[10], x[2], &c[11], x[3]),
                ),
                &add(
                    &pair(&c[12], x[4], &c[13], x[5]),
                    &pair(&c[14], x[6], &c[15], x[7]),
                ),
            ),
            &add(
                &pair(&c[16], x[8], &c[17], x[9]),
                &add(
                    &pair(&c[18], u0[0], &c[19], u0[1]),
                    &pair(&c[20], u1[0], &c[21], u1[1]),
                ),
            ),
        );
        let own = add(
            &add(
                &pair(&c[0], w[0], &c[1], w[1]),
                &pair(&c[2], w[2], &c[3], w[3]),
            ),
            &add(
                &pair(&c[4], w[4], &c[5], w[5]),
                &pair(&c[6], w[6], &c[7], w[7]),
            ),
        );
        add(&own, &source)
    }

    /// The weighted acceleration `a_w = c_w . w`, m/s^2.
    #[inline(always)]
    pub fn weighted(&self, w: &FilterState) -> f64 {
        weighted(&self.output, w)
    }
}

/// The real modal basis of the continuous filter, `A_w V = V diag(B_j)` with
/// `B_j = [[sigma_j, omega_j], [-omega_j, sigma_j]]`, and the eigenvalues
/// `sigma_j + i omega_j` (one complex pair per section: every Q of W_k exceeds 1/2).
/// The matrix is block lower triangular, so the eigenvector of section `j` is zero in
/// the sections before it, `(omega, mu)` in its own, and follows by forward
/// substitution in the later ones.
fn filter_modes(filter: &Realisation) -> (FilterMatrix, [Complex<f64>; 4]) {
    let sections = sections();
    let mut modes = FilterMatrix::zeros();
    let mut eigenvalues = [Complex::new(0.0, 0.0); 4];
    for (j, section) in sections.iter().enumerate() {
        let zeta = 1.0 / (2.0 * section.q);
        let mu = Complex::new(-zeta, (1.0 - zeta * zeta).sqrt()) * section.omega;
        let mut v = [Complex::new(0.0, 0.0); FILTER_STATES];
        v[2 * j] = Complex::new(section.omega, 0.0);
        v[2 * j + 1] = mu;
        for i in j + 1..sections.len() {
            let (p, q) = (2 * i, 2 * i + 1);
            let rhs =
                |row: usize| -> Complex<f64> { (0..p).map(|k| v[k] * filter.a[(row, k)]).sum() };
            let (r0, r1) = (rhs(p), rhs(q));
            // (mu I - A_ii) [v_p, v_q] = [r0, r1], A_ii = [[a, b], [c, d]].
            let (a, b, c, d) = (
                filter.a[(p, p)],
                filter.a[(p, q)],
                filter.a[(q, p)],
                filter.a[(q, q)],
            );
            let (m00, m01, m10, m11) =
                (mu - a, Complex::new(-b, 0.0), Complex::new(-c, 0.0), mu - d);
            let determinant = m00 * m11 - m01 * m10;
            v[p] = (r0 * m11 - m01 * r1) / determinant;
            v[q] = (m00 * r1 - m10 * r0) / determinant;
        }
        for (k, entry) in v.iter().enumerate() {
            modes[(k, 2 * j)] = entry.re;
            modes[(k, 2 * j + 1)] = entry.im;
        }
        eigenvalues[j] = mu;
    }
    (modes, eigenvalues)
}

/// What the decoupled form needs of the filter alone: it does not depend on the design,
/// so it is computed once per process.
#[derive(Clone, Copy, Debug)]
struct FilterBasis {
    filter: Realisation,
    modes: FilterMatrix,
    inverse_modes: FilterMatrix,
    eigenvalues: [Complex<f64>; 4],
}

fn filter_basis() -> Option<FilterBasis> {
    static BASIS: std::sync::OnceLock<Option<FilterBasis>> = std::sync::OnceLock::new();
    *BASIS.get_or_init(|| {
        let filter = realisation();
        let (modes, eigenvalues) = filter_modes(&filter);
        Some(FilterBasis {
            inverse_modes: modes.try_inverse()?,
            filter,
            modes,
            eigenvalues,
        })
    })
}

type Matrix2 = SMatrix<f64, 2, 2>;

/// Each filter block discretised over `h` with the first-order hold of its input:
/// `(Lambda_j as [p, q, r, s], Gamma1, Gamma2 / h)`.
#[derive(Clone, Copy, Debug)]
struct FilterBlocks {
    h: u64,
    blocks: [([f64; 4], Matrix2, Matrix2); 4],
}

/// [`FilterBlocks`] for `h`. They depend on `h` alone, so each thread keeps the last
/// one: the designs of a run share it, and the 6x6 exponentials are computed once.
fn filter_blocks(eigenvalues: &[Complex<f64>; 4], h: f64) -> FilterBlocks {
    thread_local! {
        static LAST: std::cell::Cell<Option<FilterBlocks>> = const { std::cell::Cell::new(None) };
    }
    LAST.with(|last| match last.get() {
        Some(cached) if cached.h == h.to_bits() => cached,
        _ => {
            let computed = FilterBlocks {
                h: h.to_bits(),
                blocks: eigenvalues.map(|mu| discretised_block(mu, h)),
            };
            last.set(Some(computed));
            computed
        }
    })
}

/// One filter block `[[sigma, omega], [-omega, sigma]]` over `h`, from the exponential
/// of the block augmented with its input and the input's slope.
fn discretised_block(mu: Complex<f64>, h: f64) -> ([f64; 4], Matrix2, Matrix2) {
    let mut augmented = SMatrix::<f64, 6, 6>::zeros();
    augmented[(0, 0)] = mu.re * h;
    augmented[(0, 1)] = mu.im * h;
    augmented[(1, 0)] = -mu.im * h;
    augmented[(1, 1)] = mu.re * h;
    for i in 0..2 {
        augmented[(i, 2 + i)] = h;
        augmented[(2 + i, 4 + i)] = h;
    }
    let exp = augmented.exp();
    let block = [exp[(0, 0)], exp[(0, 1)], exp[(1, 0)], exp[(1, 1)]];
    let gamma1 = exp.fixed_view::<2, 2>(0, 2).into_owned();
    let gamma2 = exp.fixed_view::<2, 2>(0, 4).into_owned() / h;
    (block, gamma1, gamma2)
}

/// Largest accepted condition number of one 4x4 Sylvester block of
/// [`DecoupledFilter::new`]: a vehicle mode this close to a filter mode would cost
/// digits in the cancellation of `a_w = c V psi + c V Y eta + ...`.
const MAX_SYLVESTER_CONDITION: f64 = 1e6;

/// The filter driven by the road only, in its own modal coordinates: the fast form next
/// to the modal vehicle recurrence (`x = W eta + G1 u`), cheap to build and to step.
///
/// With `X` solving the Sylvester equation `X A - A_w X = b_w s` (`s` the seat row),
/// `zeta = w - X x` obeys `zeta' = A_w zeta - X B u`: the vehicle no longer drives it.
/// In the real modal bases, `X = V Y W^-1` with `Y D - D_w Y = V^-1 b_w s W`
/// (`D = W^-1 A W` and `D_w` block diagonal), a 4x4 system for each pair of a filter
/// block and a vehicle block, singular only when the two share an eigenvalue. Each
/// filter block of `phi` (`zeta = V phi`) is then discretised exactly with the
/// first-order hold of the road input (a 6x6 exponential), and shifted,
/// `psi = phi - G1_phi u`, so that a step is 4 damped rotations and 2 input columns:
/// `psi[k+1] = Lambda psi[k] + (Lambda G1_phi + G0_phi) u[k]`. The physical state is
/// `w = V psi + V Y eta + M_u u` with `M_u = V G1_phi + X G1`, and `a_w = c_w w`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct DecoupledFilter {
    /// `Lambda` by its diagonal `(p, s)` and its off-diagonal `(q, r)` entries per
    /// block `(a, b) -> (p a + q b, r a + s b)`.
    diagonal: FilterState,
    across: FilterState,
    /// Columns of `Lambda G1_phi + G0_phi`.
    input: [FilterState; INPUTS],
    /// `c V`, `c V Y` and `c M_u`: `a_w = c V psi + c V Y eta + c M_u u`.
    of_filter: FilterState,
    of_vehicle: State,
    of_input: RoadInput,
    /// `V`, `V^-1`, `V Y` and `M_u`, for `w = V psi + V Y eta + M_u u` and back.
    modes: FilterMatrix,
    inverse_modes: FilterMatrix,
    of_eta: SMatrix<f64, FILTER_STATES, STATES>,
    of_u: SMatrix<f64, FILTER_STATES, INPUTS>,
}

impl DecoupledFilter {
    /// For the vehicle `x' = A x + B u` with seat row `seat`, its real modal basis `W`
    /// (and `W^-1`) and the `G1` of its modal form; `None` when a vehicle mode is too
    /// close to a filter mode.
    pub fn new(
        (a, b, seat): (&SystemMatrix, &InputMatrix, &State),
        (modes_w, inverse_w, g1): (&SystemMatrix, &SystemMatrix, &InputMatrix),
        h: f64,
    ) -> Option<Self> {
        let FilterBasis {
            filter,
            modes: v,
            inverse_modes: inverse_v,
            eigenvalues,
        } = filter_basis()?;
        let d = inverse_w * a * modes_w;
        let coupling = inverse_v * filter.b * SVector::from(*seat).transpose() * modes_w;
        let mut y = SMatrix::<f64, FILTER_STATES, STATES>::zeros();
        for (fb, mu) in eigenvalues.iter().enumerate() {
            let d_f = [[mu.re, mu.im], [-mu.im, mu.re]];
            for mb in 0..STATES / 2 {
                let d_m = |r: usize, c: usize| d[(2 * mb + r, 2 * mb + c)];
                // Y_fm D_m - D_f Y_fm = K_fm, Y_fm 2x2 unknown by rows (y00 y01 y10 y11).
                let system = nalgebra::Matrix4::from_fn(|equation, unknown| {
                    let (i, j) = (equation / 2, equation % 2);
                    let (r, c) = (unknown / 2, unknown % 2);
                    let from_vehicle = if i == r { d_m(c, j) } else { 0.0 };
                    let from_filter = if c == j { d_f[i][r] } else { 0.0 };
                    from_vehicle - from_filter
                });
                let inverse = system.try_inverse()?;
                let condition = system.norm() * inverse.norm();
                if condition.is_nan() || condition > MAX_SYLVESTER_CONDITION {
                    return None;
                }
                let rhs = nalgebra::Vector4::from_fn(|equation, _| {
                    coupling[(2 * fb + equation / 2, 2 * mb + equation % 2)]
                });
                let solution = inverse * rhs;
                for (k, value) in solution.iter().enumerate() {
                    y[(2 * fb + k / 2, 2 * mb + k % 2)] = *value;
                }
            }
        }
        // phi' = D_w phi + E u with E = -V^-1 X B = -Y W^-1 B.
        let e = -(y * inverse_w * b);
        let mut blocks = [[0.0; 4]; 4];
        let mut g0_phi = SMatrix::<f64, FILTER_STATES, INPUTS>::zeros();
        let mut g1_phi = SMatrix::<f64, FILTER_STATES, INPUTS>::zeros();
        let discretised = filter_blocks(&eigenvalues, h);
        for (fb, &(block, gamma1, gamma2)) in discretised.blocks.iter().enumerate() {
            blocks[fb] = block;
            let e_f = e.fixed_view::<2, INPUTS>(2 * fb, 0).into_owned();
            g0_phi
                .fixed_view_mut::<2, INPUTS>(2 * fb, 0)
                .copy_from(&((gamma1 - gamma2) * e_f));
            g1_phi
                .fixed_view_mut::<2, INPUTS>(2 * fb, 0)
                .copy_from(&(gamma2 * e_f));
        }
        let lambda = FilterMatrix::from_fn(|r, c| {
            if r / 2 == c / 2 {
                blocks[r / 2][2 * (r % 2) + c % 2]
            } else {
                0.0
            }
        });
        let input = lambda * g1_phi + g0_phi;
        let of_eta = v * y;
        let of_u = v * g1_phi + of_eta * inverse_w * g1;
        let c = SVector::<f64, FILTER_STATES>::from(filter.c).transpose();
        let (of_filter, of_vehicle, of_input) = (c * v, c * of_eta, c * of_u);
        Some(DecoupledFilter {
            diagonal: std::array::from_fn(|i| blocks[i / 2][3 * (i % 2)]),
            across: std::array::from_fn(|i| blocks[i / 2][1 + i % 2]),
            input: std::array::from_fn(|j| std::array::from_fn(|r| input[(r, j)])),
            of_filter: std::array::from_fn(|i| of_filter[i]),
            of_vehicle: std::array::from_fn(|i| of_vehicle[i]),
            of_input: [of_input[0], of_input[1]],
            modes: v,
            inverse_modes: inverse_v,
            of_eta,
            of_u,
        })
    }

    /// `psi[k+1] = Lambda psi[k] + J u[k]`, element-wise over the 8 states (it
    /// vectorises): `Lambda psi = diagonal * psi + across * (psi with each pair swapped)`.
    #[inline(always)]
    pub fn step(&self, psi: &FilterState, u: RoadInput) -> FilterState {
        let [j0, j1] = &self.input;
        let (diagonal, across) = (&self.diagonal, &self.across);
        let swapped: FilterState = std::array::from_fn(|i| psi[i ^ 1]);
        std::array::from_fn(|i| {
            dot4(
                [diagonal[i], across[i], j0[i], j1[i]],
                [psi[i], swapped[i], u[0], u[1]],
            )
        })
    }

    /// The diagonal and off-diagonal entries of `Lambda`, the input columns and the
    /// row `c V` of the filter's own part of `a_w`, for [`super::fused::FusedStep`].
    pub fn parts(
        &self,
    ) -> (
        &FilterState,
        &FilterState,
        &[FilterState; INPUTS],
        &FilterState,
    ) {
        (&self.diagonal, &self.across, &self.input, &self.of_filter)
    }

    /// The filter's own part `c V psi` of `a_w`.
    #[inline(always)]
    pub fn weighted_own(&self, psi: &FilterState) -> f64 {
        weighted(&self.of_filter, psi)
    }

    /// The coefficients of `eta` and `u` in `a_w` (`c V Y` and `c M_u`), to be read
    /// with the vehicle's other signals.
    pub fn weighted_of_vehicle(&self) -> (State, RoadInput) {
        (self.of_vehicle, self.of_input)
    }

    /// The physical filter state `w = V psi + V Y eta + M_u u`.
    pub fn physical_state(&self, psi: &FilterState, eta: &State, u: RoadInput) -> FilterState {
        let w = self.modes * SVector::from(*psi)
            + self.of_eta * SVector::from(*eta)
            + self.of_u * SVector::from(u);
        w.into()
    }

    /// The coordinates `psi = V^-1 (w - V Y eta - M_u u)`.
    pub fn coordinates(&self, w: &FilterState, eta: &State, u: RoadInput) -> FilterState {
        let shifted =
            SVector::from(*w) - self.of_eta * SVector::from(*eta) - self.of_u * SVector::from(u);
        (self.inverse_modes * shifted).into()
    }
}

/// The output row `c_w` of [`realisation`]: `a_w = c_w . w`.
pub(crate) fn weighting_output_row() -> FilterState {
    realisation().c
}

/// `a_w = c_w . w` of a physical filter state.
pub(crate) fn weighted_acceleration(c: &FilterState, w: &FilterState) -> f64 {
    weighted(c, w)
}

/// `c_w . w` with the output row of [`realisation`].
#[inline(always)]
fn weighted(c: &FilterState, w: &FilterState) -> f64 {
    let block = |f: usize| c[2 * f].mul_add(w[2 * f], c[2 * f + 1] * w[2 * f + 1]);
    (block(0) + block(1)) + (block(2) + block(3))
}

#[inline(always)]
fn pair(a: &FilterState, wa: f64, b: &FilterState, wb: f64) -> FilterState {
    std::array::from_fn(|i| a[i] * wa + b[i] * wb)
}

#[inline(always)]
fn add(a: &FilterState, b: &FilterState) -> FilterState {
    std::array::from_fn(|i| a[i] + b[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decibels(gain: f64) -> f64 {
        20.0 * gain.log10()
    }

    fn at(f: f64) -> Complex<f64> {
        Complex::new(0.0, omega(f))
    }

    #[test]
    fn the_formula_gives_the_standards_spot_values() {
        // ISO 8041 parameters: 1 Hz -6.33 dB (0.482), 4 Hz -0.29 dB, 6.3 Hz +0.46 dB,
        // 16 Hz -2.28 dB, 63 Hz -14.61 dB (values rounded to 0.01 dB).
        for (f, expected) in [
            (1.0, -6.33),
            (4.0, -0.29),
            (6.3, 0.46),
            (16.0, -2.28),
            (63.0, -14.61),
        ] {
            let got = decibels(wk_formula(at(f)).norm());
            assert!(
                (got - expected).abs() <= 0.01,
                "{f} Hz: {got:.3} dB, expected {expected} dB"
            );
        }
        assert!((wk_formula(at(1.0)).norm() - 0.482).abs() < 5e-4);
    }

    #[test]
    fn the_realisation_has_the_standards_gain_in_every_third_octave_band() {
        // Band centres 10^(n/10) Hz from 0.5 (n = -3) to 80 Hz (n = 19).
        let filter = realisation();
        for n in -3..=19 {
            let f = 10f64.powf(f64::from(n) / 10.0);
            let (formula, realised) = (wk_formula(at(f)), filter.transfer(at(f)));
            let db = (decibels(realised.norm()) - decibels(formula.norm())).abs();
            assert!(db < 0.01, "{f:.3} Hz: {db:.2e} dB apart");
            assert!(
                (realised - formula).norm() < 1e-12 * formula.norm(),
                "{f:.3} Hz: the phase agrees too"
            );
        }
    }

    /// A source that is a pure sine of `f` Hz and unit amplitude, `a = x[0]`:
    /// `x[0]' = omega x[1]`, `x[1]' = -omega x[0]`, the other states still.
    fn sine_source(f: f64) -> (SystemMatrix, InputMatrix, State) {
        let mut a = SystemMatrix::zeros();
        a[(0, 1)] = omega(f);
        a[(1, 0)] = -omega(f);
        let mut seat = [0.0; STATES];
        seat[0] = 1.0;
        (a, InputMatrix::zeros(), seat)
    }

    #[test]
    fn a_sine_comes_out_scaled_by_the_weightings_gain() {
        // The discrete filter driven by an exact sine: after 30 s of transient (the
        // slowest pole, the 0.4 Hz high pass, has decayed by e^-53), the steady response is
        // g sin(omega t + phi), and y(t)^2 + y(t + T/4)^2 = g^2 for any t.
        // h = 1/1024 s makes a quarter period a whole number of steps at these frequencies.
        let h = 1.0 / 1024.0;
        for f in [1.0, 4.0, 8.0, 16.0] {
            let (a, b, seat) = sine_source(f);
            let filter = FilterStep::new(&a, &b, &seat, h);
            let source_step = (a * h).exp();
            let mut x = [0.0; STATES];
            x[1] = 1.0; // sin at t = 0, cos = 1
            let mut w = [0.0; FILTER_STATES];
            let mut weighted = Vec::new();
            for _ in 0..32_768 {
                w = filter.step(&w, &x, [0.0; 2], [0.0; 2]);
                x = (source_step * SVector::from(x)).into();
                weighted.push(filter.weighted(&w));
            }
            let quarter = (0.25 / f / h).round() as usize;
            assert!((quarter as f64 * h - 0.25 / f).abs() < 1e-12);
            let expected = wk_formula(at(f)).norm();
            for k in [30_720, 31_001, 32_000] {
                let amplitude = weighted[k].hypot(weighted[k + quarter]);
                assert!(
                    (amplitude - expected).abs() < 1e-9 * expected,
                    "{f} Hz: amplitude {amplitude} vs gain {expected}"
                );
            }
        }
    }
}
