//! The eigen-decomposition of a real symmetric 5x5 matrix (the undamped modes'
//! `M^(-1/2) K M^(-1/2)`, [`super::undamped`]): Householder reduction to tridiagonal
//! form with the transformations accumulated, then the QL iteration with implicit
//! Wilkinson shifts on the tridiagonal matrix, each rotation applied to the
//! accumulated basis (Golub & Van Loan, "Matrix Computations", §8.3; Wilkinson &
//! Reinsch's `tred2` and `tql2`). Fixed-size arrays throughout: the general-purpose
//! routine of a linear-algebra library spends most of its time on a matrix this small
//! in its bookkeeping.

use super::dynamics::DOF;

/// A real 5x5 matrix, row by row.
type Square = [[f64; DOF]; DOF];

/// The most QL iterations for one eigenvalue; two or three are the rule.
const MAX_ITERATIONS: usize = 30;

/// The eigenvalues (in no particular order) and an orthonormal basis of eigenvectors,
/// column `k` of the matrix for eigenvalue `k`, of the symmetric `a` (only its lower
/// triangle is read); `None` if the iteration does not converge (a non-finite entry).
pub(crate) fn symmetric_eigen(a: &Square) -> Option<([f64; DOF], Square)> {
    let (mut z, mut diagonal, mut off) = tridiagonal(a);
    ql_iteration(&mut diagonal, &mut off, &mut z)?;
    Some((diagonal, z))
}

/// `a = Z T Z^T` with `T` tridiagonal: `Z` (orthogonal), `T`'s diagonal and its
/// sub-diagonal (`off[i]` is `T[i][i - 1]`, `off[0] = 0`). The Householder reflections
/// zero row `i`'s entries left of the sub-diagonal, from the last row up.
// The reflections update triangles of rows and columns together, by index.
#[allow(clippy::needless_range_loop)]
fn tridiagonal(a: &Square) -> (Square, [f64; DOF], [f64; DOF]) {
    // The lower triangle, mirrored.
    let mut z: Square = std::array::from_fn(|i| std::array::from_fn(|j| a[i.max(j)][i.min(j)]));
    let (mut diagonal, mut off) = ([0.0; DOF], [0.0; DOF]);
    for i in (1..DOF).rev() {
        let l = i - 1;
        let mut h = 0.0;
        if l > 0 {
            let scale: f64 = z[i][..=l].iter().map(|v| v.abs()).sum();
            if scale == 0.0 {
                off[i] = z[i][l];
            } else {
                // The reflection v = x -+ |x| e_l of row i's scaled entries x.
                for k in 0..=l {
                    z[i][k] /= scale;
                    h += z[i][k] * z[i][k];
                }
                let f = z[i][l];
                let g = if f >= 0.0 { -h.sqrt() } else { h.sqrt() };
                off[i] = scale * g;
                h -= f * g;
                z[i][l] = f - g;
                // p = A v / h in off[..=l], and K = v^T p / 2h.
                let mut f = 0.0;
                for j in 0..=l {
                    z[j][i] = z[i][j] / h;
                    let mut g = 0.0;
                    for k in 0..=j {
                        g += z[j][k] * z[i][k];
                    }
                    for k in j + 1..=l {
                        g += z[k][j] * z[i][k];
                    }
                    off[j] = g / h;
                    f += off[j] * z[i][j];
                }
                let half = f / (h + h);
                // A - v q^T - q v^T with q = p - K v, on the lower triangle.
                for j in 0..=l {
                    let f = z[i][j];
                    let g = off[j] - half * f;
                    off[j] = g;
                    for k in 0..=j {
                        z[j][k] -= f * off[k] + g * z[i][k];
                    }
                }
            }
        } else {
            off[i] = z[i][l];
        }
        diagonal[i] = h;
    }
    diagonal[0] = 0.0;
    off[0] = 0.0;
    // Z, the product of the reflections, from the first up.
    for i in 0..DOF {
        if diagonal[i] != 0.0 {
            for j in 0..i {
                let mut g = 0.0;
                for k in 0..i {
                    g += z[i][k] * z[k][j];
                }
                for k in 0..i {
                    z[k][j] -= g * z[k][i];
                }
            }
        }
        diagonal[i] = z[i][i];
        z[i][i] = 1.0;
        for j in 0..i {
            z[j][i] = 0.0;
            z[i][j] = 0.0;
        }
    }
    (z, diagonal, off)
}

/// The QL iteration with implicit shifts on the tridiagonal matrix (`diagonal`, and
/// `off[i]` below the diagonal in row `i`), its rotations applied to the columns of
/// `z`: `diagonal` ends as the eigenvalues and `z`'s columns as their eigenvectors.
/// Each eigenvalue in turn, from the first: the iteration splits the matrix where a
/// sub-diagonal entry is below the rounding of its neighbours, and shifts by the
/// eigenvalue of the leading 2x2 block nearer its corner (Wilkinson's shift).
fn ql_iteration(diagonal: &mut [f64; DOF], off: &mut [f64; DOF], z: &mut Square) -> Option<()> {
    // off[i] becomes the entry right of the diagonal in row i.
    for i in 1..DOF {
        off[i - 1] = off[i];
    }
    off[DOF - 1] = 0.0;
    for l in 0..DOF {
        let mut iterations = 0;
        loop {
            let mut m = l;
            while m < DOF - 1 {
                let size = diagonal[m].abs() + diagonal[m + 1].abs();
                if off[m].abs() <= f64::EPSILON * size {
                    break;
                }
                m += 1;
            }
            if m == l {
                break;
            }
            iterations += 1;
            if iterations > MAX_ITERATIONS {
                return None;
            }
            // The shift, and the chase of the bulge from row m up to row l.
            let mut g = (diagonal[l + 1] - diagonal[l]) / (2.0 * off[l]);
            let mut r = (g * g + 1.0).sqrt();
            g = diagonal[m] - diagonal[l] + off[l] / (g + r.copysign(g));
            let (mut s, mut c, mut p) = (1.0, 1.0, 0.0);
            let mut deflated = false;
            for i in (l..m).rev() {
                let f = s * off[i];
                let b = c * off[i];
                r = (f * f + g * g).sqrt();
                off[i + 1] = r;
                if r == 0.0 {
                    // An underflow: the matrix splits at i; start again there.
                    diagonal[i + 1] -= p;
                    off[m] = 0.0;
                    deflated = true;
                    break;
                }
                (s, c) = (f / r, g / r);
                g = diagonal[i + 1] - p;
                r = (diagonal[i] - g) * s + 2.0 * c * b;
                p = s * r;
                diagonal[i + 1] = g + p;
                g = c * r - b;
                for row in z.iter_mut() {
                    let f = row[i + 1];
                    row[i + 1] = s * row[i] + c * f;
                    row[i] = c * row[i] - s * f;
                }
            }
            if deflated {
                continue;
            }
            diagonal[l] -= p;
            off[l] = g;
            off[m] = 0.0;
        }
    }
    diagonal.iter().all(|d| d.is_finite()).then_some(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SMatrix;

    /// `a`'s decomposition: `Z^T Z = I`, `A Z = Z diag(d)`, and the eigenvalues those of
    /// nalgebra's general routine.
    fn assert_decomposes(a: &Square) {
        let (values, z) = symmetric_eigen(a).expect("converges");
        let matrix = SMatrix::<f64, DOF, DOF>::from_fn(|i, j| a[i][j]);
        let basis = SMatrix::<f64, DOF, DOF>::from_fn(|i, j| z[i][j]);
        let size = matrix.norm();
        let orthogonality = basis.transpose() * basis - SMatrix::<f64, DOF, DOF>::identity();
        assert!(orthogonality.amax() < 1e-14, "Z^T Z - I = {orthogonality}");
        let residual =
            matrix * basis - basis * SMatrix::<f64, DOF, DOF>::from_diagonal(&values.into());
        assert!(residual.amax() < 1e-14 * size, "A Z - Z D = {residual}");
        let mut ours = values;
        let mut theirs: Vec<f64> = matrix
            .symmetric_eigen()
            .eigenvalues
            .iter()
            .copied()
            .collect();
        ours.sort_by(f64::total_cmp);
        theirs.sort_by(f64::total_cmp);
        for (x, y) in ours.iter().zip(&theirs) {
            assert!((x - y).abs() <= 1e-14 * size, "{ours:?} against {theirs:?}");
        }
    }

    #[test]
    fn decomposes_symmetric_matrices() {
        // A vehicle-like stiffness (seat, bounce, pitch, two wheels: the wheels do not
        // touch each other or the seat), a dense one, a diagonal one, one with a
        // double eigenvalue and one with a zero row.
        let vehicle = [
            [90.0, -90.0, 40.0, 0.0, 0.0],
            [-90.0, 130.0, -10.0, -60.0, -55.0],
            [40.0, -10.0, 150.0, 70.0, -80.0],
            [0.0, -60.0, 70.0, 4800.0, 0.0],
            [0.0, -55.0, -80.0, 0.0, 4650.0],
        ];
        let dense: Square = std::array::from_fn(|i| {
            std::array::from_fn(|j| ((i * 7 + j * 7 + i * j) % 11) as f64 - 5.0)
        });
        let diagonal: Square =
            std::array::from_fn(|i| std::array::from_fn(|j| if i == j { i as f64 } else { 0.0 }));
        let mut double = diagonal;
        double[1][1] = 3.0;
        double[3][1] = 1e-3;
        double[1][3] = 1e-3;
        let mut zero_row = dense;
        zero_row[2] = [0.0; DOF];
        for row in &mut zero_row {
            row[2] = 0.0;
        }
        for a in [vehicle, dense, diagonal, double, zero_row] {
            assert_decomposes(&a);
        }
    }

    #[test]
    fn refuses_a_matrix_that_is_not_finite() {
        let mut a: Square = [[1.0; DOF]; DOF];
        a[3][1] = f64::NAN;
        a[1][3] = f64::NAN;
        assert!(symmetric_eigen(&a).is_none());
    }
}
