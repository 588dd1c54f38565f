//! The vehicle's modes: the eigenvalues and eigenvectors of the system matrix
//! `A = [[0, I], [-M^-1 K, -M^-1 C]]`, in the real basis the modal form runs in
//! ([`super::modal`], MODEL.md §1.5 "Modal form").
//!
//! Each eigenvector is `x = [q; lambda q]` with `q` in the null space of the 5x5
//! `N(lambda) = M^-1 P(lambda)`, `P(lambda) = lambda^2 M + lambda C + K`, so the work is
//! on 5x5 complex matrices, an eighth of the 10x10 problem's. The estimates come first
//! from the undamped modes ([`super::undamped`]), and so does the rule for refining
//! them: Newton's method in the undamped modes' basis, every eigenpair at once across
//! vector lanes. Where a pair's result fails its residual check (1.4 % of the pairs of
//! the design box's corners and random designs), inverse iteration on `N` from the same
//! estimate refines it instead ([`eigenpair`]). Where the damping couples two modes of
//! nearly the same frequency so strongly that two estimates are drawn to one eigenvalue
//! (4 of the 384 corners and random designs of the design box), the result fails
//! [`verified_basis`]'s checks and the estimates come from the QR iteration on `A`
//! instead ([`super::eigenvalues`]), refined by inverse iteration. Where neither gives a
//! well-conditioned basis (a mode near critical damping), there is none, and the dense
//! form is used.

use nalgebra::Complex;

use super::dynamics::{DOF, STATES, SystemMatrix};
use super::eigenvalues::eigenvalues;
use super::simd::{InstructionSet, Kind};
use super::undamped::{Request, Undamped};

/// Number of 2x2 blocks of the real modal form.
pub(crate) const BLOCKS: usize = STATES / 2;
/// Largest accepted condition number (Frobenius) of the mode matrix `W`: beyond it the
/// change of basis could cost more than a few digits.
const MAX_CONDITION: f64 = 1e8;
/// The most steps of [`eigenpair`]'s iteration: three are the rule.
const MAX_STEPS: usize = 12;

pub(super) type C = Complex<f64>;
/// A complex vector of the five degrees of freedom.
pub(super) type Dof = [C; DOF];
/// A real 5x5 matrix, row by row.
pub(super) type Square = [[f64; DOF]; DOF];

/// One 2x2 block of the real modal form.
#[derive(Clone, Copy, Debug)]
pub(crate) enum EigenBlock {
    /// A complex pair `sigma +- i omega`, basis (real part, imaginary part).
    Oscillatory(C),
    /// Two real eigenvalues, basis their two eigenvectors.
    Decaying(f64, f64),
}

/// The real modal basis: the blocks' eigenvalues, the mode matrix `W` (per block, the
/// real and imaginary parts of the pair's eigenvector, or the two real eigenvectors)
/// and its inverse.
pub(crate) struct Decomposition {
    pub blocks: [EigenBlock; BLOCKS],
    pub modes: SystemMatrix,
    pub inverse_modes: SystemMatrix,
}

/// The modal basis of `A`, or `None` where it is defective or ill-conditioned.
/// `masses` is the diagonal of `M`, with `K` and `C` symmetric.
pub(crate) fn decompose(a: &SystemMatrix, masses: &[f64; DOF]) -> Option<Decomposition> {
    let pencil = Pencil::new(a, masses);
    // Early returns, not `and_then` and `or_else`: each of those moved the 1.7 kB
    // result once more (moves of structures are about a tenth of a new design's setup).
    if let Some((undamped, estimates)) = undamped_estimates(&pencil) {
        let refined = (&undamped, InstructionSet::widest());
        let decomposition = verified_basis(a, &pencil, &estimates, Some(refined));
        if decomposition.is_some() {
            return decomposition;
        }
    }
    verified_basis(a, &pencil, &qr_estimates(a)?, None)
}

/// The undamped modes ([`Undamped`]) and their estimates.
fn undamped_estimates(pencil: &Pencil) -> Option<(Undamped, Estimates)> {
    let undamped = Undamped::new(&pencil.stiffness, &pencil.damping, &pencil.masses)?;
    let estimates = undamped.estimates();
    Some((undamped, estimates))
}

/// Whether the undamped modes' estimates give the modal basis, without the QR
/// iteration's (for the tests of how far the cheap path reaches).
#[cfg(test)]
pub(crate) fn undamped_estimates_suffice(a: &SystemMatrix, masses: &[f64; DOF]) -> bool {
    let pencil = Pencil::new(a, masses);
    undamped_estimates(&pencil).is_some_and(|(undamped, e)| {
        verified_basis(a, &pencil, &e, Some((&undamped, InstructionSet::widest()))).is_some()
    })
}

/// `N(mu) = mu^2 I - mu A22 - A21` of `A = [[0, I], [A21, A22]]`, and `M`.
struct Pencil {
    /// `A21 = -M^-1 K`, row by row.
    stiffness: Square,
    /// `A22 = -M^-1 C`.
    damping: Square,
    masses: [f64; DOF],
    stiffness_norm: f64,
    damping_norm: f64,
}

impl Pencil {
    fn new(a: &SystemMatrix, masses: &[f64; DOF]) -> Self {
        let stiffness: Square = std::array::from_fn(|i| std::array::from_fn(|j| a[(DOF + i, j)]));
        let damping: Square =
            std::array::from_fn(|i| std::array::from_fn(|j| a[(DOF + i, DOF + j)]));
        let norm = |m: &Square| m.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
        Pencil {
            stiffness_norm: norm(&stiffness),
            damping_norm: norm(&damping),
            stiffness,
            damping,
            masses: *masses,
        }
    }

    /// A bound of `N(mu)`'s size, `|mu|^2 sqrt(5) + |mu| |A22| + |A21|` (Frobenius).
    fn size(&self, mu: C) -> f64 {
        let magnitude = modulus(mu);
        magnitude * (magnitude * (DOF as f64).sqrt() + self.damping_norm) + self.stiffness_norm
    }

    /// `A21 q` and `A22 q`, of which `N(mu) q = mu^2 q - mu A22 q - A21 q`.
    fn products(&self, q: &Dof) -> Products {
        let row_times_q = |row: &[f64; DOF]| {
            row.iter()
                .zip(q)
                .fold(C::ZERO, |sum, (entry, q)| sum + q * *entry)
        };
        Products {
            stiffness: self.stiffness.each_ref().map(row_times_q),
            damping: self.damping.each_ref().map(row_times_q),
        }
    }
}

/// `A21 q` and `A22 q` of one vector `q`.
struct Products {
    stiffness: Dof,
    damping: Dof,
}

impl Products {
    /// `N(mu) q`.
    fn residual(&self, mu: C, q: &Dof) -> Dof {
        std::array::from_fn(|i| mu * (mu * q[i] - self.damping[i]) - self.stiffness[i])
    }
}

/// The eigenvalues of `A` grouped in 2x2 blocks, each with the vector its refinement
/// starts from.
pub(super) type Estimates = [(EigenBlock, Start); BLOCKS];

/// The vector a block's inverse iteration ([`eigenpair`]) starts from, made only when
/// it is needed (Newton's method from the undamped estimates needs none).
#[derive(Clone, Copy, Debug)]
pub(super) enum Start {
    /// A vector of ones (the QR estimates).
    Ones,
    /// The block's undamped mode, tilted at this eigenvalue or not
    /// ([`Undamped::start_vector`]).
    Mode(Option<C>),
}

/// The eigenvalues to find, in the blocks' order (a pair's with positive imaginary part,
/// or a block's two real ones), and how many there are.
fn requests(estimates: &Estimates) -> ([Request; 2 * BLOCKS], usize) {
    let mut requests = [Request {
        mode: 0,
        estimate: C::ZERO,
    }; 2 * BLOCKS];
    let mut count = 0;
    for (mode, (block, _)) in estimates.iter().enumerate() {
        let values = match *block {
            EigenBlock::Oscillatory(lambda) => [Some(lambda), None],
            EigenBlock::Decaying(l1, l2) => [Some(C::new(l1, 0.0)), Some(C::new(l2, 0.0))],
        };
        for estimate in values.into_iter().flatten() {
            requests[count] = Request { mode, estimate };
            count += 1;
        }
    }
    (requests, count)
}

/// How many of the eigenpairs Newton's refinement serves (its result passes its
/// residual check in the modal basis), of how many, with each instruction set the CPU
/// has, whose results must agree bit for bit, and each served pair's residual on `A`'s
/// rows (`N(lambda) q` for a unit `q`) within `1e-12` of `N`'s size (for the tests).
#[cfg(test)]
pub(crate) fn newton_serves(a: &SystemMatrix, masses: &[f64; DOF]) -> (usize, usize) {
    let pencil = Pencil::new(a, masses);
    let Some((undamped, estimates)) = undamped_estimates(&pencil) else {
        return (0, 0);
    };
    let (requests, count) = requests(&estimates);
    let results: Vec<_> = InstructionSet::available()
        .into_iter()
        .map(|set| undamped.refine(&requests[..count], set))
        .collect();
    for other in &results[1..] {
        let bits = |r: &[Option<(C, Dof)>]| -> Vec<u64> {
            r.iter()
                .flatten()
                .flat_map(|(l, q)| std::iter::once(*l).chain(q.iter().copied()))
                .flat_map(|c| [c.re.to_bits(), c.im.to_bits()])
                .collect()
        };
        assert_eq!(
            bits(&results[0]),
            bits(other),
            "the instruction sets disagree"
        );
    }
    for (lambda, q) in results[0].iter().flatten() {
        let q = normalised(*q).expect("a finite vector");
        let residual = pencil.products(&q).residual(*lambda, &q);
        let size = length(&residual);
        assert!(
            size <= 1e-12 * pencil.size(*lambda),
            "N(lambda) q = {size:e} at lambda = {lambda}"
        );
    }
    (results[0].iter().flatten().count(), count)
}

/// Estimates from the QR iteration on `A` ([`eigenvalues`]): complex pairs (the one
/// with positive imaginary part) and real eigenvalues two by two, in increasing order,
/// each refined from a vector of ones.
fn qr_estimates(a: &SystemMatrix) -> Option<Estimates> {
    let eigenvalues = eigenvalues(a)?;
    let mut blocks = [(EigenBlock::Decaying(0.0, 0.0), Start::Ones); BLOCKS];
    let mut count = 0;
    for &lambda in eigenvalues.iter().filter(|l| l.im > 0.0) {
        blocks.get_mut(count)?.0 = EigenBlock::Oscillatory(lambda);
        count += 1;
    }
    let mut real = [0.0; STATES];
    let mut reals = 0;
    for lambda in eigenvalues.iter().filter(|l| l.im == 0.0) {
        real[reals] = lambda.re;
        reals += 1;
    }
    let real = &mut real[..reals];
    real.sort_by(f64::total_cmp);
    for pair in real.chunks_exact(2) {
        blocks.get_mut(count)?.0 = EigenBlock::Decaying(pair[0], pair[1]);
        count += 1;
    }
    // An odd count of real eigenvalues leaves one out of the chunks, hence too few blocks.
    (count == BLOCKS).then_some(blocks)
}

/// The refined eigenpairs of `estimates` as a modal basis, or `None` if a refinement
/// fails, a block changes kind, the eigenvalues do not sum to `A`'s trace (an estimate
/// drawn to another's eigenvalue leaves one out), or `W` is ill-conditioned. With the
/// `undamped` modes the estimates came from (block `j` is mode `j`'s), every pair is
/// first refined by Newton's method ([`Undamped::refine`], with the instruction set's
/// vector lanes); [`eigenpair`] checks each and takes over where it falls short.
fn verified_basis(
    a: &SystemMatrix,
    pencil: &Pencil,
    estimates: &Estimates,
    undamped: Option<(&Undamped, InstructionSet)>,
) -> Option<Decomposition> {
    let norm = a.norm();
    let (requests, count) = requests(estimates);
    let refined = undamped.map(|(undamped, set)| undamped.refine(&requests[..count], set));
    let mut next = 0;
    let mut pair = |estimate: C, m: usize, start: Start| {
        let newton = refined.as_ref().and_then(|r| r[next]);
        next += 1;
        if let Some((lambda, q)) = newton {
            return Some((state_vector(&normalised(q)?, lambda), lambda));
        }
        let start = match (start, undamped) {
            (Start::Mode(tilt), Some((undamped, _))) => undamped.start_vector(m, tilt),
            _ => [C::new(1.0, 0.0); DOF],
        };
        eigenpair(pencil, norm, estimate, &start)
    };
    let mut modes = SystemMatrix::zeros();
    let mut blocks = [EigenBlock::Decaying(0.0, 0.0); BLOCKS];
    let (mut sum, mut magnitude) = (0.0, 0.0);
    for (m, &(block, start)) in estimates.iter().enumerate() {
        let (first, second): ([f64; STATES], [f64; STATES]) = match block {
            EigenBlock::Oscillatory(estimate) => {
                let (v, lambda) = pair(estimate, m, start)?;
                if lambda.im <= 0.0 {
                    return None;
                }
                blocks[m] = EigenBlock::Oscillatory(lambda);
                (sum, magnitude) = (sum + 2.0 * lambda.re, magnitude + 2.0 * modulus(lambda));
                (v.map(|c| c.re), v.map(|c| c.im))
            }
            EigenBlock::Decaying(estimate1, estimate2) => {
                // A real shift and a real start keep the iteration real, unless the
                // functional has no real root.
                let (v1, l1) = pair(C::new(estimate1, 0.0), m, start)?;
                let (v2, l2) = pair(C::new(estimate2, 0.0), m, start)?;
                if l1.im != 0.0 || l2.im != 0.0 {
                    return None;
                }
                blocks[m] = EigenBlock::Decaying(l1.re, l2.re);
                (sum, magnitude) = (sum + l1.re + l2.re, magnitude + l1.re.abs() + l2.re.abs());
                (v1.map(|c| c.re), v2.map(|c| c.re))
            }
        };
        for i in 0..STATES {
            modes[(i, 2 * m)] = first[i];
            modes[(i, 2 * m + 1)] = second[i];
        }
    }
    if (sum - a.trace()).abs() > 1e-10 * magnitude {
        return None;
    }
    let inverse_modes = inverse(&modes)?;
    let condition = modes.norm() * inverse_modes.norm();
    (condition <= MAX_CONDITION).then_some(Decomposition {
        blocks,
        modes,
        inverse_modes,
    })
}

/// `w^-1` by Gauss-Jordan elimination in place with partial pivoting (row
/// interchanges, undone on the columns at the end), or `None` if `w` is singular.
/// With AVX2 the same operations run four lanes an instruction, the same numbers bit
/// for bit (no multiply and add is fused into one).
fn inverse(w: &SystemMatrix) -> Option<SystemMatrix> {
    inverse_with(w, InstructionSet::widest())
}

/// [`inverse`] with the instruction set `set`.
fn inverse_with(w: &SystemMatrix, set: InstructionSet) -> Option<SystemMatrix> {
    match set.kind() {
        Kind::Baseline => gauss_jordan(w),
        // SAFETY: holding an `InstructionSet` of a wider kind guarantees the CPU has
        // AVX2 and FMA (every wider set includes them).
        #[cfg(target_arch = "x86_64")]
        Kind::Avx2Fma | Kind::Avx512 => {
            #[allow(unsafe_code)]
            unsafe {
                gauss_jordan_avx2(w)
            }
        }
    }
}

/// [`gauss_jordan`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn gauss_jordan_avx2(w: &SystemMatrix) -> Option<SystemMatrix> {
    gauss_jordan(w)
}

/// The elimination of [`inverse`]. The rows are padded to a whole number of 4-lane
/// vectors and aligned to them, so that no vector store splits across cache lines
/// (a load of a split store is not forwarded and waits for the cache), and they are
/// interchanged by index, not moved.
#[inline(always)]
fn gauss_jordan(w: &SystemMatrix) -> Option<SystemMatrix> {
    const WIDTH: usize = STATES.div_ceil(4) * 4;
    #[derive(Clone, Copy)]
    #[repr(align(32))]
    struct Row([f64; WIDTH]);
    let mut rows: [Row; STATES] = std::array::from_fn(|i| {
        Row(std::array::from_fn(|j| {
            if j < STATES { w[(i, j)] } else { 0.0 }
        }))
    });
    // `order[k]` is the row in place `k`.
    let mut order: [usize; STATES] = std::array::from_fn(|k| k);
    let mut pivots = [0; STATES];
    for k in 0..STATES {
        // The largest `|entry|` of column `k` on or below the diagonal, the first of
        // equals, with the best so far held, not reloaded (a load at the index just
        // chosen would wait for the choice at every candidate).
        let (mut pivot_place, mut largest) = (k, rows[order[k]].0[k].abs());
        for place in k + 1..STATES {
            let size = rows[order[place]].0[k].abs();
            if size > largest {
                (pivot_place, largest) = (place, size);
            }
        }
        order.swap(k, pivot_place);
        pivots[k] = pivot_place;
        let pivot_row = order[k];
        let pivot = rows[pivot_row].0[k];
        if pivot == 0.0 || !pivot.is_finite() {
            return None;
        }
        let scale = 1.0 / pivot;
        // Entry `k` is replaced by 1 in the pivot row and by 0 in the others, then
        // scaled or reduced with the rest of its row, by a bit mask in the registers: a
        // store of the one entry would stall the next load of its row (a store is not
        // forwarded to a wider load), and a branch on `j == k` would not vectorise.
        let others: [u64; WIDTH] = std::array::from_fn(|j| if j == k { 0 } else { u64::MAX });
        let entries = |row: &Row, at_k: f64| -> [f64; WIDTH] {
            std::array::from_fn(|j| {
                f64::from_bits(row.0[j].to_bits() & others[j] | at_k.to_bits() & !others[j])
            })
        };
        let pivot_line = Row(entries(&rows[pivot_row], 1.0).map(|v| v * scale));
        rows[pivot_row] = pivot_line;
        for (i, line) in rows.iter_mut().enumerate() {
            if i != pivot_row {
                let factor = line.0[k];
                let reduced = entries(line, 0.0);
                line.0 = std::array::from_fn(|j| reduced[j] - factor * pivot_line.0[j]);
            }
        }
    }
    // The row interchanges of `w` are column interchanges of its inverse, in reverse.
    let mut columns: [usize; STATES] = std::array::from_fn(|j| j);
    for k in (0..STATES).rev() {
        columns.swap(k, pivots[k]);
    }
    Some(SystemMatrix::from_fn(|i, j| rows[order[i]].0[columns[j]]))
}

/// The eigenvector of `A` (unit norm) for the eigenvalue near `estimate`, and the
/// eigenvalue to full accuracy, by inverse iteration on the 5x5 `N(lambda)` from
/// `start` with Rayleigh-functional eigenvalues.
///
/// Each step takes the eigenvalue of the current vector `q`: `P` is symmetric, so
/// `M q` is `N`'s left null vector and the root of `(M q)^T N(mu) q = 0`
/// ([`functional_root`]) is stationary in `q`, its error the square of the vector's.
/// It then improves the vector with the factors of `N(sigma)` at the last shift
/// `sigma`: by residual inverse iteration, `q - N(sigma)^-1 N(lambda) q` (Neumaier's,
/// which converges to `N(lambda)`'s null vector at a rate of the shift's error), or,
/// when that is too slow (the residual fell by less than a thousandfold), by inverse
/// iteration with new factors at `lambda` (which converges to `N(lambda)`'s own smallest
/// eigenvector, so its error is of the order of the shift's). From the undamped
/// estimates this takes two factorisations and three steps. The iteration stops when
/// the residual `N(lambda) q`, which is `A x - lambda x`'s last rows for
/// `x = [q; lambda q]`, is below `1e-13` of `N`'s size, and the residual is checked on
/// `A`'s scale.
fn eigenpair(
    pencil: &Pencil,
    norm_of_a: f64,
    estimate: C,
    start: &Dof,
) -> Option<([C; STATES], C)> {
    // The shift a hair off the estimate, so that the factorisation is not singular.
    let factor = |lambda: C| PencilLu::new(pencil, lambda * (1.0 + 1e-14));
    let mut lu = factor(estimate)?;
    let mut q = normalised(lu.solve(start))?;
    let mut lambda = estimate;
    let mut previous = 0.0;
    for _ in 0..MAX_STEPS {
        let products = pencil.products(&q);
        lambda = functional_root(pencil, &q, &products, lambda);
        let residual = products.residual(lambda, &q);
        let size = length(&residual);
        if size <= 1e-13 * pencil.size(lambda) {
            // A x - lambda x = [0; -N(lambda) q] / |x|.
            let norm = (1.0 + lambda.norm_sqr()).sqrt();
            return (size / norm <= 1e-12 * norm_of_a).then(|| (state_vector(&q, lambda), lambda));
        }
        q = if size > 1e-3 * previous {
            lu = factor(lambda)?;
            normalised(lu.solve(&q))?
        } else {
            let correction = lu.solve(&residual);
            normalised(std::array::from_fn(|i| q[i] - correction[i]))?
        };
        previous = size;
    }
    None
}

/// `A`'s eigenvector `x = [q; lambda q] / |x|` of a unit `q`.
fn state_vector(q: &Dof, lambda: C) -> [C; STATES] {
    let scale = 1.0 / (1.0 + lambda.norm_sqr()).sqrt();
    std::array::from_fn(|i| {
        if i < DOF {
            q[i] * scale
        } else {
            lambda * q[i - DOF] * scale
        }
    })
}

/// `|v|`, the Euclidean length of a complex vector.
fn length(v: &Dof) -> f64 {
    v.iter().map(C::norm_sqr).sum::<f64>().sqrt()
}

/// `q / |q|`, or `None` if `|q|` is zero or not finite.
fn normalised(q: Dof) -> Option<Dof> {
    let norm = length(&q);
    let scale = 1.0 / norm;
    (norm.is_finite() && norm > 0.0).then(|| q.map(|c| c * scale))
}

/// The LU factors of `N(mu)` with partial pivoting (by `|re| + |im|`), in real and
/// imaginary parts; the pivots are stored as their inverses.
struct PencilLu {
    re: Square,
    im: Square,
    rows: [usize; DOF],
}

impl PencilLu {
    /// `None` if a pivot is exactly zero.
    #[inline(always)]
    fn new(pencil: &Pencil, mu: C) -> Option<Self> {
        let (square_re, square_im) = (mu.re * mu.re - mu.im * mu.im, 2.0 * mu.re * mu.im);
        let mut re: Square = std::array::from_fn(|i| {
            std::array::from_fn(|j| -mu.re * pencil.damping[i][j] - pencil.stiffness[i][j])
        });
        let mut im: Square =
            std::array::from_fn(|i| std::array::from_fn(|j| -mu.im * pencil.damping[i][j]));
        for i in 0..DOF {
            re[i][i] += square_re;
            im[i][i] += square_im;
        }
        let mut rows: [usize; DOF] = std::array::from_fn(|i| i);
        for k in 0..DOF {
            let mut pivot_row = k;
            let mut largest = re[k][k].abs() + im[k][k].abs();
            for i in k + 1..DOF {
                let size = re[i][k].abs() + im[i][k].abs();
                if size > largest {
                    (pivot_row, largest) = (i, size);
                }
            }
            if largest == 0.0 {
                return None;
            }
            if pivot_row != k {
                re.swap(k, pivot_row);
                im.swap(k, pivot_row);
                rows.swap(k, pivot_row);
            }
            let scale = 1.0 / (re[k][k] * re[k][k] + im[k][k] * im[k][k]);
            let (inverse_re, inverse_im) = (re[k][k] * scale, -im[k][k] * scale);
            (re[k][k], im[k][k]) = (inverse_re, inverse_im);
            for i in k + 1..DOF {
                let (a, b) = (re[i][k], im[i][k]);
                let (m_re, m_im) = (
                    a * inverse_re - b * inverse_im,
                    a * inverse_im + b * inverse_re,
                );
                (re[i][k], im[i][k]) = (m_re, m_im);
                for j in k + 1..DOF {
                    let (p, q) = (re[k][j], im[k][j]);
                    re[i][j] -= m_re * p - m_im * q;
                    im[i][j] -= m_re * q + m_im * p;
                }
            }
        }
        Some(PencilLu { re, im, rows })
    }

    /// `N(mu)^-1 b`.
    #[inline(always)]
    fn solve(&self, b: &Dof) -> Dof {
        let (f, g) = (&self.re, &self.im);
        let mut re: [f64; DOF] = std::array::from_fn(|i| b[self.rows[i]].re);
        let mut im: [f64; DOF] = std::array::from_fn(|i| b[self.rows[i]].im);
        for i in 1..DOF {
            for j in 0..i {
                re[i] -= f[i][j] * re[j] - g[i][j] * im[j];
                im[i] -= f[i][j] * im[j] + g[i][j] * re[j];
            }
        }
        for i in (0..DOF).rev() {
            for j in i + 1..DOF {
                re[i] -= f[i][j] * re[j] - g[i][j] * im[j];
                im[i] -= f[i][j] * im[j] + g[i][j] * re[j];
            }
            (re[i], im[i]) = (
                re[i] * f[i][i] - im[i] * g[i][i],
                re[i] * g[i][i] + im[i] * f[i][i],
            );
        }
        std::array::from_fn(|i| C::new(re[i], im[i]))
    }
}

/// The root nearest `near` of `mu^2 y^T q - mu y^T A22 q - y^T A21 q = 0`, `y = M q`
/// (`y^T N(mu) q = q^T P(mu) q`): the larger root from the formula and the smaller as
/// the product over it, so that neither cancels.
fn functional_root(pencil: &Pencil, q: &Dof, products: &Products, near: C) -> C {
    // y^T A21 q, y^T A22 q and y^T q with y = M q.
    let (mut stiffness, mut damping, mut mass) = (C::ZERO, C::ZERO, C::ZERO);
    for (i, (q, mass_i)) in q.iter().zip(pencil.masses).enumerate() {
        let y = q * mass_i;
        stiffness += y * products.stiffness[i];
        damping += y * products.damping[i];
        mass += y * q;
    }
    let (linear, constant) = (-damping / mass, -stiffness / mass);
    let root = square_root(linear * linear - constant * 4.0);
    let (plus, minus) = (-linear + root, -linear - root);
    let larger = if plus.norm_sqr() >= minus.norm_sqr() {
        plus
    } else {
        minus
    } * 0.5;
    let smaller = constant / larger;
    if (larger - near).norm_sqr() <= (smaller - near).norm_sqr() {
        larger
    } else {
        smaller
    }
}

/// `|z|`, scaled by the larger part so that the squares neither overflow nor
/// underflow (the C library's `hypot` is a little more accurate, at several times the
/// cost).
fn modulus(z: C) -> f64 {
    let scale = z.re.abs().max(z.im.abs());
    if scale == 0.0 || !scale.is_finite() {
        return scale;
    }
    let (re, im) = (z.re / scale, z.im / scale);
    scale * (re * re + im * im).sqrt()
}

/// The principal square root of `z` from `|z|` and two real square roots (no polar
/// form): `sqrt((|z| + |re|)/2)` is the larger part, and the smaller is `im` over twice
/// it, so that neither cancels.
fn square_root(z: C) -> C {
    let modulus = modulus(z);
    if modulus == 0.0 {
        return C::ZERO;
    }
    let larger = (0.5 * (modulus + z.re.abs())).sqrt();
    let smaller = z.im / (2.0 * larger);
    if z.re >= 0.0 {
        C::new(larger, smaller)
    } else {
        C::new(smaller.abs(), larger.copysign(z.im))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Parameters;
    use crate::model::dynamics::MechanicalMatrices;
    use crate::model::dynamics::tests::overdamped_seat;

    /// The ten eigenvalues of a basis, conjugates included, in a fixed order.
    fn spectrum(decomposition: &Decomposition) -> Vec<C> {
        let mut values: Vec<C> = decomposition
            .blocks
            .iter()
            .flat_map(|block| match *block {
                EigenBlock::Oscillatory(l) => [l, l.conj()],
                EigenBlock::Decaying(l1, l2) => [C::new(l1, 0.0), C::new(l2, 0.0)],
            })
            .collect();
        values.sort_by(|x, y| x.im.total_cmp(&y.im).then(x.re.total_cmp(&y.re)));
        values
    }

    /// `W^-1 A W` is block diagonal with each block's eigenvalue, to `tolerance` of `A`.
    fn assert_diagonalises(a: &SystemMatrix, decomposition: &Decomposition, tolerance: f64) {
        let r = decomposition.inverse_modes * a * decomposition.modes;
        for (m, block) in decomposition.blocks.iter().enumerate() {
            let expected = match *block {
                EigenBlock::Oscillatory(l) => [[l.re, l.im], [-l.im, l.re]],
                EigenBlock::Decaying(l1, l2) => [[l1, 0.0], [0.0, l2]],
            };
            for i in 0..STATES {
                for j in 0..STATES {
                    let want = if i / 2 == m && j / 2 == m {
                        expected[i % 2][j % 2]
                    } else if i / 2 == m || j / 2 == m {
                        0.0
                    } else {
                        continue;
                    };
                    assert!(
                        (r[(i, j)] - want).abs() <= tolerance * a.norm(),
                        "W^-1 A W at ({i}, {j}): {} against {want}",
                        r[(i, j)]
                    );
                }
            }
        }
    }

    #[test]
    fn newton_inverse_iteration_and_the_qr_estimates_give_the_same_modes() {
        // Newton's method from the undamped estimates is the rule, inverse iteration
        // from them its fall-back, and the QR estimates the rarely taken last resort:
        // on designs where all three serve, all bases diagonalise A and give the same
        // eigenvalues.
        let mut stiff_wheels = Parameters::default();
        (stiff_wheels.k_s1, stiff_wheels.c_s1, stiff_wheels.c_s2) = (20_000.0, 2_000.0, 500.0);
        for params in [Parameters::default(), overdamped_seat(), stiff_wheels] {
            let mechanics = MechanicalMatrices::new(&params);
            let (a, _) = mechanics.state_space();
            let pencil = Pencil::new(&a, &mechanics.masses());
            let (undamped, estimates) = undamped_estimates(&pencil).expect("positive stiffness");
            let set = InstructionSet::widest();
            let newton = verified_basis(&a, &pencil, &estimates, Some((&undamped, set)))
                .expect("Newton's path serves");
            let inverse_iteration =
                verified_basis(&a, &pencil, &estimates, None).expect("inverse iteration serves");
            let qr = verified_basis(&a, &pencil, &qr_estimates(&a).expect("QR converges"), None)
                .expect("the QR path serves");
            for decomposition in [&newton, &inverse_iteration, &qr] {
                assert_diagonalises(&a, decomposition, 1e-13);
            }
            for other in [&inverse_iteration, &qr] {
                for (x, y) in spectrum(&newton).iter().zip(spectrum(other)) {
                    assert!((x - y).norm() <= 1e-13 * x.norm(), "{x} against {y}");
                }
            }
        }
    }

    #[test]
    fn the_square_root_is_the_principal_one() {
        for (re, im) in [
            (4.0, 0.0),
            (-4.0, 0.0),
            (-4.0, -0.0),
            (3.0, 4.0),
            (-3.0, 4.0),
            (-3.0, -4.0),
            (1e-300, 1e300),
            (-1e10, 1e-10),
            (0.0, 2.0),
        ] {
            let z = C::new(re, im);
            let (got, want) = (square_root(z), z.sqrt());
            assert!(
                (got - want).norm() <= 4.0 * f64::EPSILON * want.norm(),
                "sqrt({z}) = {got}, want {want}"
            );
            assert!(got.re >= 0.0, "sqrt({z}) = {got} is not principal");
        }
        assert_eq!(square_root(C::ZERO), C::ZERO);
    }

    #[test]
    fn the_inverse_inverts_and_refuses_singular_matrices() {
        let w = SystemMatrix::from_fn(|i, j| {
            ((i * 7 + j * 3) % 11) as f64 - 5.0 + if i == j { 0.5 } else { 0.0 }
        });
        let inverted = inverse(&w).expect("regular");
        let reference = w.try_inverse().expect("regular");
        let product = w * inverted;
        for i in 0..STATES {
            for j in 0..STATES {
                let identity = if i == j { 1.0 } else { 0.0 };
                assert!((product[(i, j)] - identity).abs() < 1e-12, "{product}");
                assert!((inverted[(i, j)] - reference[(i, j)]).abs() < 1e-12);
            }
        }
        let mut singular = SystemMatrix::identity();
        singular[(4, 4)] = 0.0;
        assert!(inverse(&singular).is_none());
        let mut infinite = w;
        infinite[(0, 0)] = f64::INFINITY;
        assert!(inverse(&infinite).is_none());
    }

    #[test]
    fn the_inverse_has_the_same_bits_with_every_instruction_set() {
        // The mode matrices of the design box's kind of vehicle and dense matrices with
        // every pivot order, zeros and signed zeros among the entries.
        let mut matrices: Vec<SystemMatrix> = [Parameters::default(), overdamped_seat()]
            .iter()
            .map(|params| {
                let mechanics = MechanicalMatrices::new(params);
                let (a, _) = mechanics.state_space();
                decompose(&a, &mechanics.masses())
                    .expect("a modal basis")
                    .modes
            })
            .collect();
        for seed in 0..64_usize {
            matrices.push(SystemMatrix::from_fn(|i, j| {
                let n = (seed * 131 + i * 17 + j * 29) % 23;
                match n {
                    0 => 0.0,
                    1 => -0.0,
                    _ => (n as f64 - 11.5) / (1.0 + ((seed + i + 2 * j) % 5) as f64),
                }
            }));
        }
        for w in &matrices {
            let baseline = inverse_with(w, InstructionSet::available()[0]);
            for set in InstructionSet::available() {
                let other = inverse_with(w, set);
                let bits = |m: &Option<SystemMatrix>| m.map(|m| m.map(f64::to_bits));
                assert_eq!(bits(&other), bits(&baseline), "{set:?} on {w}");
            }
        }
    }

    #[test]
    fn the_pencil_factors_solve_the_pencil() {
        let mut a = SystemMatrix::zeros();
        for i in 0..DOF {
            a[(i, DOF + i)] = 1.0;
            for j in 0..DOF {
                a[(DOF + i, j)] = -((1 + i * j) as f64) * if i == j { 40.0 } else { 3.0 };
                a[(DOF + i, DOF + j)] = -((2 + i + j) as f64) * 0.5;
            }
        }
        let pencil = Pencil::new(&a, &[1.0; DOF]);
        let mu = C::new(-2.0, 7.0);
        let lu = PencilLu::new(&pencil, mu).expect("regular");
        let b: Dof = std::array::from_fn(|i| C::new(i as f64 - 1.5, 0.5 * i as f64));
        let x = lu.solve(&b);
        let rows = pencil.products(&x).residual(mu, &x);
        for i in 0..DOF {
            assert!(
                (rows[i] - b[i]).norm() < 1e-12,
                "row {i}: {} vs {}",
                rows[i],
                b[i]
            );
        }
    }
}
