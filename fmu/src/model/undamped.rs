//! The undamped modes and what [`super::modes`] takes from them: the eigenvalue
//! estimates, and Newton's refinement of every eigenpair at once, one per SIMD lane.
//!
//! `K phi = omega^2 M phi` is a symmetric 5x5 problem in the mass-normalised basis
//! `u = M^(1/2) phi` of `M^(-1/2) K M^(-1/2)`. In that basis the damped problem is
//! `Q(lambda) z = 0`, `Q(lambda) = lambda^2 I + lambda D + Omega^2`, with the symmetric
//! `D = U^T M^(-1/2) C M^(-1/2) U`, and its eigenvectors are `q = M^(-1/2) U z`. Where
//! the modes are apart, `D`'s off-diagonal part (the damping's coupling) moves each
//! eigenvalue only a little from its mode's own `lambda^2 + d_jj lambda + omega_j^2 = 0`,
//! which gives the estimates; Newton's method on mode `j`'s Schur complement of `Q`
//! then refines them to the rounding in two or three steps, with a 4x4 factorisation
//! each.

use nalgebra::SMatrix;

use super::dynamics::DOF;
use super::modes::{BLOCKS, C, Dof, EigenBlock, Estimates, Square, Start};
use super::simd::{InstructionSet, Kind};
use super::symmetric::symmetric_eigen;

/// The most steps of [`Undamped::refine`]: three are the rule.
const NEWTON_STEPS: usize = 6;
/// [`Undamped::refine`] stops when its step's square is below this fraction of the
/// eigenvalue's: the step is the last eigenvalue's error, and the new one's is of the
/// order of its square.
const NEWTON_TOLERANCE: f64 = 1e-14;
/// The other modes of one mode's Schur complement.
const OTHERS: usize = DOF - 1;
/// Eigenpairs refined side by side: one per lane of an AVX-512 register, and enough for
/// five pairs with three modes that decay without oscillating (ten real eigenvalues
/// take two rounds).
const LANES: usize = 8;

/// The undamped modes in the mass-normalised basis, in increasing order of `omega`.
pub(super) struct Undamped {
    /// `1 / sqrt(m_i)`.
    inverse_root: [f64; DOF],
    /// `U`: column `k` is mode `k`'s `u`.
    basis: SMatrix<f64, DOF, DOF>,
    /// `omega_k^2`.
    omega2: [f64; DOF],
    /// `D`, symmetric.
    coupling: SMatrix<f64, DOF, DOF>,
    /// `|D|` and `|Omega^2|` (Frobenius), of which `Q(lambda)`'s size.
    coupling_norm: f64,
    stiffness_norm: f64,
}

/// One eigenpair to refine: the mode it belongs to, and its eigenvalue's estimate.
#[derive(Clone, Copy, Debug)]
pub(super) struct Request {
    pub mode: usize,
    pub estimate: C,
}

impl Undamped {
    /// From `A21 = -M^-1 K` and `A22 = -M^-1 C` (row by row) and `M`'s diagonal, or
    /// `None` where a stiffness is not positive or the damping not finite.
    pub(super) fn new(stiffness: &Square, damping: &Square, masses: &[f64; DOF]) -> Option<Self> {
        let root = masses.map(f64::sqrt);
        let inverse_root = root.map(|r| 1.0 / r);
        // M^(-1/2) K M^(-1/2) = -M^(1/2) A21 M^(-1/2), and the same for C with A22, made
        // exactly symmetric (the rounding of A's entries is not).
        let scaled = |matrix: &Square| {
            SMatrix::<f64, DOF, DOF>::from_fn(|i, j| {
                let entry = |i: usize, j: usize| -matrix[i][j] * root[i] * inverse_root[j];
                0.5 * (entry(i, j) + entry(j, i))
            })
        };
        let (stiffness, damping) = (scaled(stiffness), scaled(damping));
        let rows: Square = std::array::from_fn(|i| std::array::from_fn(|j| stiffness[(i, j)]));
        let (values, vectors) = symmetric_eigen(&rows)?;
        let mut order: [usize; DOF] = std::array::from_fn(|j| j);
        order.sort_by(|&i, &j| values[i].total_cmp(&values[j]));
        let omega2: [f64; DOF] = order.map(|j| values[j]);
        let basis = SMatrix::<f64, DOF, DOF>::from_fn(|i, k| vectors[i][order[k]]);
        let coupling = basis.transpose() * damping * basis;
        let valid = omega2.iter().all(|w| *w > 0.0) && coupling.iter().all(|d| d.is_finite());
        valid.then_some(Undamped {
            inverse_root,
            basis,
            omega2,
            coupling_norm: coupling.norm(),
            stiffness_norm: omega2.iter().map(|w| w * w).sum::<f64>().sqrt(),
            coupling,
        })
    }

    /// `q = M^(-1/2) U z`.
    fn physical(&self, z: &Dof) -> Dof {
        std::array::from_fn(|i| {
            let mut sum = C::ZERO;
            for (k, zk) in z.iter().enumerate() {
                sum += zk * self.basis[(i, k)];
            }
            sum * self.inverse_root[i]
        })
    }

    /// The estimates, block `j` from mode `j`. Mode `j`'s own damping `d_jj` gives the
    /// roots `lambda_0` of `p_j(lambda) = lambda^2 + d_jj lambda + omega_j^2`: a pair if
    /// `d_jj < 2 omega_j`, two decays otherwise. The damping's coupling `e_jk = d_jk`
    /// (`k != j`) then moves the eigenvalue to second order,
    /// `p_j(lambda) = sum_k lambda^2 e_jk^2 / p_k(lambda)`, which one Newton step from
    /// `lambda_0` takes into account, and tilts the vector to first order,
    /// `z_k = -lambda e_kj / p_k(lambda)`.
    ///
    /// Where the correction is large (two modes of nearly the same frequency, which the
    /// damping mixes), it is dropped and the refinement starts from `lambda_0` and `u_j`.
    pub(super) fn estimates(&self) -> Estimates {
        let (omega2, coupling) = (&self.omega2, &self.coupling);
        // Mode j's estimate from lambda_0, and where its start vector is tilted.
        let refine = |j: usize, lambda0: C| -> (C, Start) {
            let (mut sum, slope) = (C::ZERO, lambda0 * 2.0 + coupling[(j, j)]);
            for k in (0..DOF).filter(|&k| k != j) {
                sum += lambda0 * lambda0 * (coupling[(j, k)] * coupling[(j, k)])
                    / self.own(k, lambda0);
            }
            let step = sum / slope;
            let lambda = lambda0 + step;
            if step.norm_sqr() > 0.01 * lambda0.norm_sqr() {
                // Mixed modes: no correction.
                return (lambda0, Start::Mode(None));
            }
            (lambda, Start::Mode(Some(lambda)))
        };
        std::array::from_fn(|j| {
            let half = 0.5 * coupling[(j, j)];
            let discriminant = half * half - omega2[j];
            if discriminant < 0.0 {
                let (lambda, start) = refine(j, C::new(-half, (-discriminant).sqrt()));
                (EigenBlock::Oscillatory(lambda), start)
            } else {
                // The larger root from the formula, the smaller as the product over it;
                // the vector of the first serves both.
                let larger = -half - discriminant.sqrt();
                let (first, start) = refine(j, C::new(larger, 0.0));
                let (second, _) = refine(j, C::new(omega2[j] / larger, 0.0));
                (EigenBlock::Decaying(first.re, second.re), start)
            }
        })
    }

    /// `p_k(lambda) = lambda^2 + d_kk lambda + omega_k^2`.
    fn own(&self, k: usize, lambda: C) -> C {
        lambda * (lambda + self.coupling[(k, k)]) + self.omega2[k]
    }

    /// Mode `j`'s vector `q = M^(-1/2) U z`, tilted to first order at `tilt`,
    /// `z_k = -lambda e_kj / p_k(lambda)` (`z_j = 1`), or untilted, for inverse
    /// iteration to start from ([`Start::Mode`]; only its fall-back uses it).
    pub(super) fn start_vector(&self, j: usize, tilt: Option<C>) -> Dof {
        let mut z = [C::ZERO; DOF];
        z[j] = C::new(1.0, 0.0);
        if let Some(lambda) = tilt {
            for k in (0..DOF).filter(|&k| k != j) {
                z[k] = -lambda * self.coupling[(k, j)] / self.own(k, lambda);
            }
        }
        self.physical(&z)
    }

    /// The eigenpairs `(lambda, q)` near `requests`' estimates, in their order, refined
    /// by Newton's method ([`Lanes`]), up to [`LANES`] side by side with `set`'s vector
    /// instructions; `None` for a pair whose iteration failed. The same numbers with
    /// every instruction set.
    pub(super) fn refine(
        &self,
        requests: &[Request],
        set: InstructionSet,
    ) -> [Option<(C, Dof)>; 2 * BLOCKS] {
        let mut results = [None; 2 * BLOCKS];
        for (chunk, out) in requests.chunks(LANES).zip(results.chunks_mut(LANES)) {
            let refined = match set.kind() {
                Kind::Baseline => Lanes::new(self, chunk).newton(),
                // SAFETY: calling a `target_feature` function is sound when the CPU has
                // its features, which holding an `InstructionSet` of its kind guarantees;
                // both copies are otherwise safe code.
                #[cfg(target_arch = "x86_64")]
                #[allow(unsafe_code)]
                Kind::Avx2Fma => unsafe { Lanes::newton_avx2(self, chunk) },
                #[cfg(target_arch = "x86_64")]
                #[allow(unsafe_code)]
                Kind::Avx512 => unsafe { Lanes::newton_avx512(self, chunk) },
            };
            for ((slot, request), lane) in out.iter_mut().zip(chunk).zip(refined) {
                *slot = lane.map(|(lambda, z_others)| {
                    let mut z = [C::ZERO; DOF];
                    z[request.mode] = C::new(1.0, 0.0);
                    for (k, zr) in others(request.mode).into_iter().zip(z_others) {
                        z[k] = zr;
                    }
                    (lambda, self.physical(&z))
                });
            }
        }
        results
    }
}

/// The modes other than `j`, in order.
fn others(j: usize) -> [usize; OTHERS] {
    std::array::from_fn(|r| if r < j { r } else { r + 1 })
}

/// One `f64` per lane.
type V = [f64; LANES];

/// One complex number per lane.
#[derive(Clone, Copy)]
struct Cv {
    re: V,
    im: V,
}

/// `f` of each lane.
#[inline(always)]
fn each(f: impl Fn(usize) -> f64) -> V {
    std::array::from_fn(f)
}

impl Cv {
    const ZERO: Cv = Cv {
        re: [0.0; LANES],
        im: [0.0; LANES],
    };

    #[inline(always)]
    fn add(self, o: Cv) -> Cv {
        Cv {
            re: each(|l| self.re[l] + o.re[l]),
            im: each(|l| self.im[l] + o.im[l]),
        }
    }

    #[inline(always)]
    fn sub(self, o: Cv) -> Cv {
        Cv {
            re: each(|l| self.re[l] - o.re[l]),
            im: each(|l| self.im[l] - o.im[l]),
        }
    }

    #[inline(always)]
    fn mul(self, o: Cv) -> Cv {
        Cv {
            re: each(|l| self.re[l] * o.re[l] - self.im[l] * o.im[l]),
            im: each(|l| self.re[l] * o.im[l] + self.im[l] * o.re[l]),
        }
    }

    /// Times a real number per lane.
    #[inline(always)]
    fn scale(self, x: &V) -> Cv {
        Cv {
            re: each(|l| self.re[l] * x[l]),
            im: each(|l| self.im[l] * x[l]),
        }
    }

    /// Plus a real number per lane.
    #[inline(always)]
    fn plus(self, x: &V) -> Cv {
        Cv {
            re: each(|l| self.re[l] + x[l]),
            im: self.im,
        }
    }

    /// `|self|^2`.
    #[inline(always)]
    fn norm_sqr(&self) -> V {
        each(|l| self.re[l] * self.re[l] + self.im[l] * self.im[l])
    }

    /// `1 / self`, as `conj / |self|^2` (one division).
    #[inline(always)]
    fn inverse(self) -> Cv {
        let size = self.norm_sqr();
        let scale = each(|l| 1.0 / size[l]);
        Cv {
            re: each(|l| self.re[l] * scale[l]),
            im: each(|l| -self.im[l] * scale[l]),
        }
    }

    fn lane(&self, l: usize) -> C {
        C::new(self.re[l], self.im[l])
    }
}

/// `b = Q_RR^-1 b` from [`Lanes::newton`]'s factors (`L` below the diagonal, `D^-1` on
/// it).
#[inline(always)]
fn solve(factors: &[[Cv; OTHERS]; OTHERS], b: &mut [Cv; OTHERS]) {
    for c in 0..OTHERS {
        for r in c + 1..OTHERS {
            b[r] = b[r].sub(factors[r][c].mul(b[c]));
        }
    }
    for c in (0..OTHERS).rev() {
        let mut value = b[c].mul(factors[c][c]);
        for r in c + 1..OTHERS {
            value = value.sub(factors[r][c].mul(b[r]));
        }
        b[c] = value;
    }
}

/// Up to [`LANES`] eigenpairs' Newton iterations, each lane with its mode's view of
/// `Q`: the other modes' `D` (lower triangle) and `Omega^2`, their coupling to the
/// mode, and the mode's own `d_jj` and `omega_j^2`. Unused lanes repeat the first.
struct Lanes {
    count: usize,
    d_others: [[V; OTHERS]; OTHERS],
    d_coupling: [V; OTHERS],
    omega2_others: [V; OTHERS],
    d_own: V,
    omega2_own: V,
    estimate: Cv,
    coupling_norm: f64,
    stiffness_norm: f64,
}

impl Lanes {
    #[inline(always)]
    fn new(undamped: &Undamped, requests: &[Request]) -> Self {
        let (d, omega2) = (&undamped.coupling, &undamped.omega2);
        let request: [Request; LANES] =
            std::array::from_fn(|l| requests[if l < requests.len() { l } else { 0 }]);
        let mode = request.map(|r| r.mode);
        let other = mode.map(others);
        // Each field lane by lane as one array, so that it is stored whole (the
        // iteration loads it whole at once; stores of single lanes would stall it).
        Lanes {
            count: requests.len(),
            d_others: std::array::from_fn(|r| {
                std::array::from_fn(|c| {
                    each(|l| {
                        if c <= r {
                            d[(other[l][r], other[l][c])]
                        } else {
                            0.0
                        }
                    })
                })
            }),
            d_coupling: std::array::from_fn(|r| each(|l| d[(other[l][r], mode[l])])),
            omega2_others: std::array::from_fn(|r| each(|l| omega2[other[l][r]])),
            d_own: each(|l| d[(mode[l], mode[l])]),
            omega2_own: each(|l| omega2[mode[l]]),
            estimate: Cv {
                re: each(|l| request[l].estimate.re),
                im: each(|l| request[l].estimate.im),
            },
            coupling_norm: undamped.coupling_norm,
            stiffness_norm: undamped.stiffness_norm,
        }
    }

    /// [`Lanes::new`] and [`Lanes::newton`] with AVX2 (the same operations, four lanes
    /// an instruction). The lanes are gathered in here, so that the iteration reads them
    /// as they were stored (a copy between would stall its first loads).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn newton_avx2(undamped: &Undamped, requests: &[Request]) -> [Option<(C, [C; OTHERS])>; LANES] {
        Lanes::new(undamped, requests).newton()
    }

    /// [`Lanes::new`] and [`Lanes::newton`] with AVX-512 (eight lanes an instruction).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
    fn newton_avx512(
        undamped: &Undamped,
        requests: &[Request],
    ) -> [Option<(C, [C; OTHERS])>; LANES] {
        Lanes::new(undamped, requests).newton()
    }

    /// Each lane's eigenvalue and its vector's other four components (its own is 1),
    /// by Newton's method on the Schur complement of `Q(lambda)`'s entry `(j, j)`: with
    /// `R` the other four modes, `z_j = 1` and `z_R` the solution of
    /// `Q_RR(lambda) z_R = -Q_Rj(lambda)`, the eigenvalue is the root of
    /// `f(lambda) = (Q(lambda) z)_j`, and `Q`'s symmetry makes
    /// `f'(lambda) = z^T Q'(lambda) z = 2 lambda z^T z + z^T D z`. `Q_RR` is complex
    /// symmetric and, where the modes are apart, dominated by its diagonal
    /// `p_k(lambda)`, so it is factored as `L D L^T` without pivoting.
    ///
    /// A lane fails (`None`) where its step is not finite (a vanishing pivot), the
    /// iteration wanders off, or it does not settle within [`NEWTON_STEPS`]; every
    /// result is checked on `A` by the caller in any case, so an unstable factorisation
    /// costs only the fall-back's time. The steps are lane by lane, so a lane's numbers
    /// do not depend on the others or on the vector width.
    #[inline(always)]
    // The factorisation's triangular loops read best with the indices of its formulas.
    #[allow(clippy::needless_range_loop)]
    fn newton(&self) -> [Option<(C, [C; OTHERS])>; LANES] {
        let mut pending: [bool; LANES] = std::array::from_fn(|l| l < self.count);
        let mut found = [false; LANES];
        let (mut found_lambda, mut found_z) = (self.estimate, [Cv::ZERO; OTHERS]);
        let mut lambda = self.estimate;
        for _ in 0..NEWTON_STEPS {
            let square = lambda.mul(lambda);
            // Q_RR's lower triangle (in place: arrays this size made by `from_fn` are
            // copied), and the right-hand side -Q_Rj.
            let mut q = [[Cv::ZERO; OTHERS]; OTHERS];
            let mut z = [Cv::ZERO; OTHERS];
            for r in 0..OTHERS {
                for c in 0..r {
                    q[r][c] = lambda.scale(&self.d_others[r][c]);
                }
                let own = square.add(lambda.scale(&self.d_others[r][r]));
                q[r][r] = own.plus(&self.omega2_others[r]);
                let e = &self.d_coupling[r];
                z[r] = lambda.scale(&each(|l| -e[l]));
            }
            // L D L^T in place: below the diagonal L, on it D^-1.
            for c in 0..OTHERS {
                let inverse = q[c][c].inverse();
                q[c][c] = inverse;
                for r in c + 1..OTHERS {
                    let multiplier = q[r][c].mul(inverse);
                    for s in c + 1..r + 1 {
                        q[r][s] = q[r][s].sub(multiplier.mul(q[s][c]));
                    }
                }
                for r in c + 1..OTHERS {
                    q[r][c] = q[r][c].mul(inverse);
                }
            }
            solve(&q, &mut z);
            // With z_j = 1: f = lambda^2 + omega_j^2 + lambda (d_jj + d_Rj^T z_R), and,
            // as Q_RR z_R = -lambda d_Rj gives D_RR z_R = -d_Rj - (lambda + Omega_R^2 /
            // lambda) z_R, f' = 2 lambda + d_jj + d_Rj^T z_R + sum_R (lambda -
            // Omega_R^2 / lambda) z_r^2.
            let inverse_lambda = lambda.inverse();
            let (coupled, value) = self.own_row(lambda, square, &z);
            let mut tilt = Cv::ZERO;
            let mut slope_terms = [Cv::ZERO; OTHERS];
            for r in 0..OTHERS {
                let factor = lambda.sub(inverse_lambda.scale(&self.omega2_others[r]));
                slope_terms[r] = factor.mul(z[r]);
                tilt = tilt.add(slope_terms[r].mul(z[r]));
            }
            let slope = lambda.add(lambda).plus(&self.d_own).add(coupled).add(tilt);
            let step = value.mul(slope.inverse());
            // z at the new eigenvalue to first order in the step, from
            // z_R' = -Q_RR^-1 (Q_RR' z_R + d_Rj) = -Q_RR^-1 ((lambda - Omega_R^2 / lambda)
            // z_R): the same factors, one more solve.
            solve(&q, &mut slope_terms);
            for (z, derivative) in z.iter_mut().zip(&slope_terms) {
                *z = z.add(step.mul(*derivative));
            }
            for l in 0..LANES {
                if !pending[l] {
                    continue;
                }
                let (step, old) = (step.lane(l), lambda.lane(l));
                if !(step.re.is_finite() && step.im.is_finite())
                    || step.norm_sqr() > 0.01 * old.norm_sqr()
                {
                    pending[l] = false;
                    continue;
                }
                let new = old - step;
                (lambda.re[l], lambda.im[l]) = (new.re, new.im);
                // The step is the old eigenvalue's error, and the new one's is of the
                // order of its square, as is the corrected z's: once that is at the
                // rounding, so are both.
                if step.norm_sqr() <= NEWTON_TOLERANCE * new.norm_sqr() {
                    (found_lambda.re[l], found_lambda.im[l]) = (new.re, new.im);
                    for (found, z) in found_z.iter_mut().zip(&z) {
                        (found.re[l], found.im[l]) = (z.re[l], z.im[l]);
                    }
                    (found[l], pending[l]) = (true, false);
                }
            }
            if !pending.contains(&true) {
                break;
            }
        }
        let accepted = self.small_residual(found_lambda, &found_z);
        std::array::from_fn(|l| {
            (found[l] && accepted[l]).then(|| (found_lambda.lane(l), found_z.map(|z| z.lane(l))))
        })
    }

    /// `d_Rj^T z_R` and row `j` of `Q(lambda) z` with `z_j = 1`,
    /// `lambda^2 + omega_j^2 + lambda (d_jj + d_Rj^T z_R)` (`square` is `lambda^2`).
    #[inline(always)]
    fn own_row(&self, lambda: Cv, square: Cv, z: &[Cv; OTHERS]) -> (Cv, Cv) {
        let mut coupled = Cv::ZERO;
        for (zr, d) in z.iter().zip(&self.d_coupling) {
            coupled = coupled.add(zr.scale(d));
        }
        let value = square
            .plus(&self.omega2_own)
            .add(lambda.mul(coupled.plus(&self.d_own)));
        (coupled, value)
    }

    /// Whether `Q(lambda) z` (with `z_j = 1`) is below `1e-13` of `Q`'s size
    /// `|lambda|^2 sqrt(5) + |lambda| |D| + |Omega^2|` times `|z|`, lane by lane. As
    /// `N(lambda) q = M^(-1/2) U Q(lambda) z` for `q = M^(-1/2) U z`, with `U`
    /// orthogonal to the rounding, this is the check of `A x - lambda x` on `A`'s rows
    /// in the modal basis.
    #[inline(always)]
    fn small_residual(&self, lambda: Cv, z: &[Cv; OTHERS]) -> [bool; LANES] {
        let square = lambda.mul(lambda);
        // Row j, then the other rows; D_RR's upper triangle is its lower one's mirror.
        let (_, own) = self.own_row(lambda, square, z);
        let mut residual = own.norm_sqr();
        let mut length = each(|_| 1.0);
        for r in 0..OTHERS {
            let mut row = Cv {
                re: self.d_coupling[r],
                im: [0.0; LANES],
            };
            for (c, zc) in z.iter().enumerate() {
                let d = if c <= r {
                    &self.d_others[r][c]
                } else {
                    &self.d_others[c][r]
                };
                row = row.add(zc.scale(d));
            }
            let value = square
                .plus(&self.omega2_others[r])
                .mul(z[r])
                .add(lambda.mul(row));
            let (value, zr) = (value.norm_sqr(), z[r].norm_sqr());
            residual = each(|l| residual[l] + value[l]);
            length = each(|l| length[l] + zr[l]);
        }
        let size = lambda.norm_sqr();
        let magnitude = each(|l| size[l].sqrt());
        std::array::from_fn(|l| {
            let size = magnitude[l] * (magnitude[l] * (DOF as f64).sqrt() + self.coupling_norm)
                + self.stiffness_norm;
            let bound = 1e-13 * size;
            residual[l] <= bound * bound * length[l]
        })
    }
}
