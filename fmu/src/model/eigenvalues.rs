//! The eigenvalues of the 10x10 system matrix, the modal form's fall-back estimates
//! where the undamped modes' fail ([`super::modes`]): balancing,
//! a reduction to upper Hessenberg form by stabilised elementary transformations, then
//! Francis double-shift QR on the Hessenberg matrix (the classic `balanc`, `elmhes` and
//! `hqr` of EISPACK and *Numerical Recipes*, §11.5-11.6), in fixed-size arrays.
//!
//! Only the eigenvalues are computed, no Schur vectors: the modal form refines each one
//! and finds its eigenvector by inverse iteration ([`super::modes`]), so it needs
//! estimates, not a basis. That is about a third of the work of a full real Schur
//! decomposition with its orthogonal factor, which nalgebra's `Schur` computes.

use nalgebra::Complex;

use super::dynamics::{STATES, SystemMatrix};

/// The largest number of QR sweeps spent on one eigenvalue (or pair) before giving up;
/// two or three are the rule.
const MAX_SWEEPS: usize = 30;

type Square = [[f64; STATES]; STATES];

/// The eigenvalues of `a`, complex pairs as conjugates with the positive imaginary part
/// first, or `None` if the QR iteration does not converge (a non-finite matrix).
pub(crate) fn eigenvalues(a: &SystemMatrix) -> Option<[Complex<f64>; STATES]> {
    let mut h: Square = std::array::from_fn(|i| std::array::from_fn(|j| a[(i, j)]));
    if h.iter().flatten().any(|v| !v.is_finite()) {
        return None;
    }
    balance(&mut h);
    to_hessenberg(&mut h);
    hessenberg_qr(&mut h)
}

/// Scales row `i` by `1/f` and column `i` by `f` (`f` a power of 2, so exactly) until
/// each row and its column have norms within a factor 2 (`balanc`): the state-space
/// matrix mixes entries of 1 with stiffnesses over masses of thousands, and without
/// balancing the rounding of the large entries keeps the small subdiagonal entries from
/// ever looking negligible.
fn balance(h: &mut Square) {
    const RADIX: f64 = 2.0;
    let mut done = false;
    while !done {
        done = true;
        for i in 0..STATES {
            let (mut column, mut row) = (0.0, 0.0);
            for j in (0..STATES).filter(|&j| j != i) {
                column += h[j][i].abs();
                row += h[i][j].abs();
            }
            if column == 0.0 || row == 0.0 {
                continue;
            }
            let sum = column + row;
            let mut factor = 1.0;
            while column < row / RADIX {
                factor *= RADIX;
                column *= RADIX * RADIX;
            }
            while column > row * RADIX {
                factor /= RADIX;
                column /= RADIX * RADIX;
            }
            if (column + row) / factor < 0.95 * sum {
                done = false;
                for value in h[i].iter_mut() {
                    *value /= factor;
                }
                for line in h.iter_mut() {
                    line[i] *= factor;
                }
            }
        }
    }
}

/// Reduces `h` to upper Hessenberg form with the same eigenvalues: Gaussian elimination
/// of each column below the subdiagonal with the largest entry as pivot, each row
/// operation followed by the inverse column operation (a similarity). The entries
/// below the subdiagonal are set to zero.
fn to_hessenberg(h: &mut Square) {
    for m in 1..STATES - 1 {
        let mut pivot_row = m;
        for row in m + 1..STATES {
            if h[row][m - 1].abs() > h[pivot_row][m - 1].abs() {
                pivot_row = row;
            }
        }
        let pivot = h[pivot_row][m - 1];
        if pivot_row != m {
            h.swap(pivot_row, m);
            for row in h.iter_mut() {
                row.swap(pivot_row, m);
            }
        }
        if pivot == 0.0 {
            continue;
        }
        for i in m + 1..STATES {
            let multiplier = h[i][m - 1] / pivot;
            if multiplier == 0.0 {
                continue;
            }
            h[i][m - 1] = 0.0;
            let pivot_values = h[m];
            for (value, pivot_value) in h[i][m..].iter_mut().zip(&pivot_values[m..]) {
                *value -= multiplier * pivot_value;
            }
            for row in h.iter_mut() {
                row[m] += multiplier * row[i];
            }
        }
    }
}

/// The eigenvalues of the upper Hessenberg `h` by Francis double-shift QR with
/// deflation at negligible subdiagonal entries (`hqr`); `h` is overwritten.
fn hessenberg_qr(h: &mut Square) -> Option<[Complex<f64>; STATES]> {
    let mut values = [Complex::new(0.0, 0.0); STATES];
    let norm: f64 = (0..STATES)
        .flat_map(|i| (i.saturating_sub(1)..STATES).map(move |j| (i, j)))
        .map(|(i, j)| h[i][j].abs())
        .sum();
    // The active window is rows and columns l..=last; `shift` accumulates the
    // exceptional shifts subtracted from the diagonal.
    let mut last = STATES - 1;
    let mut shift = 0.0;
    let mut sweeps = 0;
    loop {
        // The start of the unreduced block that ends at `last`.
        let mut l = last;
        while l > 0 {
            let scale = match h[l - 1][l - 1].abs() + h[l][l].abs() {
                0.0 => norm,
                s => s,
            };
            if h[l][l - 1].abs() + scale == scale {
                h[l][l - 1] = 0.0;
                break;
            }
            l -= 1;
        }
        let x = h[last][last];
        if l == last {
            values[last] = Complex::new(x + shift, 0.0);
            if last == 0 {
                return Some(values);
            }
            last -= 1;
            sweeps = 0;
            continue;
        }
        let y = h[last - 1][last - 1];
        let w = h[last][last - 1] * h[last - 1][last];
        if l == last - 1 {
            // A 2x2 block: its two eigenvalues in closed form.
            let p = 0.5 * (y - x);
            let q = p * p + w;
            let z = q.abs().sqrt();
            let x = x + shift;
            if q >= 0.0 {
                let z = p + z.copysign(p);
                let larger = x + z;
                let smaller = if z != 0.0 { x - w / z } else { larger };
                values[last - 1] = Complex::new(larger, 0.0);
                values[last] = Complex::new(smaller, 0.0);
            } else {
                values[last - 1] = Complex::new(x + p, z);
                values[last] = Complex::new(x + p, -z);
            }
            if last < 2 {
                return Some(values);
            }
            last -= 2;
            sweeps = 0;
            continue;
        }
        if sweeps == MAX_SWEEPS {
            return None;
        }
        let (mut x, mut y, mut w) = (x, y, w);
        if sweeps == 10 || sweeps == 20 {
            // An exceptional shift breaks a cycle of the standard ones.
            shift += x;
            for (i, row) in h.iter_mut().enumerate().take(last + 1) {
                row[i] -= x;
            }
            let s = h[last][last - 1].abs() + h[last - 1][last - 2].abs();
            x = 0.75 * s;
            y = x;
            w = -0.4375 * s * s;
        }
        sweeps += 1;
        double_shift_sweep(h, l, last, (x, y, w));
    }
}

/// One implicit double-shift QR sweep on the window `l..=last` of `h`, the shifts being
/// the eigenvalues of the trailing 2x2 block (`x`, `y` its diagonal, `w` the product of
/// its off-diagonal entries). It starts at the lowest row `m` from which two consecutive
/// subdiagonal entries are small enough to leave out.
// The reflector updates two or three rows together, by index.
#[allow(clippy::needless_range_loop)]
fn double_shift_sweep(h: &mut Square, l: usize, last: usize, (x, y, w): (f64, f64, f64)) {
    let mut m = last - 2;
    let (mut p, mut q, mut r);
    loop {
        let z = h[m][m];
        let (r0, s0) = (x - z, y - z);
        p = (r0 * s0 - w) / h[m + 1][m] + h[m][m + 1];
        q = h[m + 1][m + 1] - z - r0 - s0;
        r = h[m + 2][m + 1];
        let s = p.abs() + q.abs() + r.abs();
        (p, q, r) = (p / s, q / s, r / s);
        if m == l {
            break;
        }
        let u = h[m][m - 1].abs() * (q.abs() + r.abs());
        let v = p.abs() * (h[m - 1][m - 1].abs() + z.abs() + h[m + 1][m + 1].abs());
        if u + v == v {
            break;
        }
        m -= 1;
    }
    for i in m + 2..=last {
        h[i][i - 2] = 0.0;
        if i != m + 2 {
            h[i][i - 3] = 0.0;
        }
    }
    for k in m..last {
        let mut scale = 0.0;
        if k != m {
            p = h[k][k - 1];
            q = h[k + 1][k - 1];
            r = if k != last - 1 { h[k + 2][k - 1] } else { 0.0 };
            scale = p.abs() + q.abs() + r.abs();
            if scale != 0.0 {
                (p, q, r) = (p / scale, q / scale, r / scale);
            }
        }
        let s = (p * p + q * q + r * r).sqrt().copysign(p);
        if s == 0.0 {
            continue;
        }
        if k == m {
            if l != m {
                h[k][k - 1] = -h[k][k - 1];
            }
        } else {
            h[k][k - 1] = -s * scale;
        }
        // The Householder reflector `I - (1, q, r)^T (x, y, z)`.
        p += s;
        let (hx, hy, hz) = (p / s, q / s, r / s);
        let (q, r) = (q / p, r / p);
        for j in k..=last {
            let mut sum = h[k][j] + q * h[k + 1][j];
            if k != last - 1 {
                sum += r * h[k + 2][j];
                h[k + 2][j] -= sum * hz;
            }
            h[k + 1][j] -= sum * hy;
            h[k][j] -= sum * hx;
        }
        for row in h.iter_mut().take(last.min(k + 3) + 1).skip(l) {
            let mut sum = hx * row[k] + hy * row[k + 1];
            if k != last - 1 {
                sum += hz * row[k + 2];
                row[k + 2] -= sum * r;
            }
            row[k + 1] -= sum * q;
            row[k] -= sum;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Parameters;
    use crate::model::dynamics::MechanicalMatrices;
    use crate::model::dynamics::tests::overdamped_seat;
    use nalgebra::linalg::Schur;

    /// `values` and `expected` as the same multiset, each within `tolerance` of its
    /// modulus.
    fn assert_same_eigenvalues(values: &[Complex<f64>], expected: &[Complex<f64>], tolerance: f64) {
        let mut unmatched: Vec<Complex<f64>> = expected.to_vec();
        for value in values {
            let (index, distance) = unmatched
                .iter()
                .map(|e| (e - value).norm())
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("as many values as expected");
            assert!(
                distance <= tolerance * value.norm().max(1.0),
                "{value} is {distance:.1e} from the nearest of {unmatched:?}"
            );
            unmatched.remove(index);
        }
    }

    #[test]
    fn the_eigenvalues_are_those_of_a_full_schur_decomposition() {
        for p in [Parameters::default(), overdamped_seat()] {
            let (a, _) = MechanicalMatrices::new(&p).state_space();
            let values = eigenvalues(&a).expect("converges");
            let schur = Schur::try_new(a, 1e-15, 10_000).expect("converges");
            let expected: Vec<_> = schur.complex_eigenvalues().iter().copied().collect();
            assert_same_eigenvalues(&values, &expected, 1e-10);
            // Conjugate pairs are exact conjugates, the positive imaginary part first.
            for (i, v) in values.iter().enumerate() {
                if v.im > 0.0 {
                    assert_eq!(values[i + 1], v.conj());
                }
            }
        }
    }

    #[test]
    fn known_eigenvalues_of_a_nonsymmetric_matrix_are_found() {
        // S D S^-1 with D holding the pairs 2 +- 3i and -4 +- 1e-4 i and the real
        // -1, -1e-3, 5, 0.25, 7, -6: a dense matrix with known eigenvalues.
        let blocks: [[f64; 4]; 5] = [
            [2.0, 3.0, -3.0, 2.0],
            [-1.0, 0.0, 0.0, -1e-3],
            [5.0, 0.0, 0.0, 0.25],
            [-4.0, 1e-4, -1e-4, -4.0],
            [7.0, 0.0, 0.0, -6.0],
        ];
        let mut d = SystemMatrix::zeros();
        for (m, [p, q, r, s]) in blocks.iter().enumerate() {
            d[(2 * m, 2 * m)] = *p;
            d[(2 * m, 2 * m + 1)] = *q;
            d[(2 * m + 1, 2 * m)] = *r;
            d[(2 * m + 1, 2 * m + 1)] = *s;
        }
        let s = SystemMatrix::from_fn(|i, j| {
            if i == j {
                2.0
            } else {
                ((i * 7 + j * 3) as f64).sin()
            }
        });
        let a = s * d * s.try_inverse().expect("invertible");
        let expected = [
            Complex::new(2.0, 3.0),
            Complex::new(2.0, -3.0),
            Complex::new(-1.0, 0.0),
            Complex::new(-1e-3, 0.0),
            Complex::new(5.0, 0.0),
            Complex::new(0.25, 0.0),
            Complex::new(-4.0, 1e-4),
            Complex::new(-4.0, -1e-4),
            Complex::new(7.0, 0.0),
            Complex::new(-6.0, 0.0),
        ];
        let values = eigenvalues(&a).expect("converges");
        assert_same_eigenvalues(&values, &expected, 1e-9);
    }

    #[test]
    fn a_non_finite_matrix_has_no_eigenvalues() {
        let mut a = SystemMatrix::identity();
        a[(3, 4)] = f64::NAN;
        assert_eq!(eigenvalues(&a), None);
    }
}
