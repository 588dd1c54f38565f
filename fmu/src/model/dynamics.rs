//! The equations of motion of MODEL.md §1 as matrices, their exact discretisation with a
//! first-order hold on the road input, and the outputs that are linear in the state.
//!
//! Generalised coordinates `q = (z_c, z_s, theta, z_1, z_2)`, state `x = (q, q')`, road
//! input `u = (z_p1, z_p2)`: `M q'' + C q' + K q = F u`, hence `x' = A x + B u`.

use nalgebra::SMatrix;

use super::Parameters;

/// Degrees of freedom (length of `q`).
pub(crate) const DOF: usize = 5;
/// Length of the state `x = (q, q')`.
pub(crate) const STATES: usize = 2 * DOF;
/// Number of road inputs (front and rear wheel).
pub(crate) const INPUTS: usize = 2;

/// A state vector `[z_c, z_s, theta, z_1, z_2, v_c, v_s, omega, v_1, v_2]`.
pub(crate) type State = [f64; STATES];
/// Road heights under the wheels `[z_p1, z_p2]`, m.
pub(crate) type RoadInput = [f64; INPUTS];

/// Continuous-time state-space matrices.
pub(crate) type SystemMatrix = SMatrix<f64, STATES, STATES>;
pub(crate) type InputMatrix = SMatrix<f64, STATES, INPUTS>;

/// `M q'' + C q' + K q = F u` for one parameter set.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct MechanicalMatrices {
    pub mass: [[f64; DOF]; DOF],
    pub damping: [[f64; DOF]; DOF],
    pub stiffness: [[f64; DOF]; DOF],
    /// `F`: how the road heights push on the coordinates (through the tyres).
    pub road: [[f64; INPUTS]; DOF],
}

/// Deflection directions `e = a . q` of the seat, front and rear suspension elements.
fn element_directions(p: &Parameters) -> [[f64; DOF]; 3] {
    [
        [1.0, -1.0, p.r, 0.0, 0.0],    // z_c - z_ps, z_ps = z_s - r theta
        [0.0, 1.0, -p.l_1, -1.0, 0.0], // z_s1 - z_1, z_s1 = z_s - l_1 theta
        [0.0, 1.0, p.l_2, 0.0, -1.0],  // z_s2 - z_2, z_s2 = z_s + l_2 theta
    ]
}

/// `sum_e coefficient_e a_e a_e^T`.
fn sum_of_outer_products(directions: &[[f64; DOF]], coefficients: &[f64]) -> [[f64; DOF]; DOF] {
    let mut matrix = [[0.0; DOF]; DOF];
    for (a, &c) in directions.iter().zip(coefficients) {
        for (i, row) in matrix.iter_mut().enumerate() {
            for (j, entry) in row.iter_mut().enumerate() {
                *entry += c * a[i] * a[j];
            }
        }
    }
    matrix
}

impl MechanicalMatrices {
    /// Each spring (damper) of deflection `e = a . q` contributes `k e^2 / 2`
    /// (`c e'^2 / 2`) to the potential (dissipation) function, that is `k a a^T` to `K`
    /// (`c a a^T` to `C`): the matrices are symmetric by construction, and the tyre
    /// springs `k_p (z_i - z_pi)^2 / 2` add `k_p` on the diagonal and `k_p` in `F`.
    pub fn new(p: &Parameters) -> Self {
        let elements = element_directions(p);
        let tyres = [[0.0, 0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 0.0, 1.0]];
        let all = [elements[0], elements[1], elements[2], tyres[0], tyres[1]];
        let stiffness = sum_of_outer_products(&all, &[p.k_ss, p.k_s1, p.k_s2, p.k_p1, p.k_p2]);
        let damping = sum_of_outer_products(&elements, &[p.c_ss, p.c_s1, p.c_s2]);
        let masses = [p.m_c, p.m_s, p.i_s, p.m_1, p.m_2];
        let mut mass = [[0.0; DOF]; DOF];
        for (i, &m) in masses.iter().enumerate() {
            mass[i][i] = m;
        }
        let mut road = [[0.0; INPUTS]; DOF];
        road[3][0] = p.k_p1;
        road[4][1] = p.k_p2;
        MechanicalMatrices {
            mass,
            damping,
            stiffness,
            road,
        }
    }

    /// The diagonal of `M`: masses and the pitch inertia.
    pub fn masses(&self) -> [f64; DOF] {
        std::array::from_fn(|i| self.mass[i][i])
    }

    /// `x' = A x + B u` with `A = [[0, I], [-M^-1 K, -M^-1 C]]`, `B = [[0], [M^-1 F]]`;
    /// `M` is diagonal, so its inverse is exact.
    pub fn state_space(&self) -> (SystemMatrix, InputMatrix) {
        let mut a = SystemMatrix::zeros();
        let mut b = InputMatrix::zeros();
        for i in 0..DOF {
            a[(i, DOF + i)] = 1.0;
            let m = self.mass[i][i];
            for j in 0..DOF {
                a[(DOF + i, j)] = -self.stiffness[i][j] / m;
                a[(DOF + i, DOF + j)] = -self.damping[i][j] / m;
            }
            for j in 0..INPUTS {
                b[(DOF + i, j)] = self.road[i][j] / m;
            }
        }
        (a, b)
    }
}

/// Number of columns of the discrete update: the state, then `u[k]`, then `u[k+1]`.
const UPDATE_COLUMNS: usize = STATES + 2 * INPUTS;

/// Exact discretisation over one step `h` with the input linear between its ends:
/// `x(h) = Phi x(0) + G0 u(0) + G1 u(h)`. Stored column-wise, `[Phi | G0 | G1]`, so the
/// update is a sum of scaled columns that the compiler vectorises over the rows.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Discretisation {
    columns: [State; UPDATE_COLUMNS],
}

type AugmentedMatrix = SMatrix<f64, UPDATE_COLUMNS, UPDATE_COLUMNS>;

impl Discretisation {
    /// `exp([[A, B, 0], [0, 0, I], [0, 0, 0]] h)` holds `Phi`, `Gamma1 = int e^(As) B`
    /// and `Gamma2` such that `x(h) = Phi x0 + Gamma1 u0 + Gamma2 (u1 - u0) / h`.
    pub fn new(a: &SystemMatrix, b: &InputMatrix, h: f64) -> Self {
        let mut augmented = AugmentedMatrix::zeros();
        augmented
            .fixed_view_mut::<STATES, STATES>(0, 0)
            .copy_from(&(a * h));
        augmented
            .fixed_view_mut::<STATES, INPUTS>(0, STATES)
            .copy_from(&(b * h));
        for i in 0..INPUTS {
            augmented[(STATES + i, STATES + INPUTS + i)] = h;
        }
        let e = augmented.exp();
        let mut columns = [[0.0; STATES]; UPDATE_COLUMNS];
        for (c, column) in columns.iter_mut().enumerate() {
            for (r, entry) in column.iter_mut().enumerate() {
                *entry = match c {
                    c if c < STATES => e[(r, c)],
                    c if c < STATES + INPUTS => e[(r, c)] - e[(r, c + INPUTS)] / h,
                    c => e[(r, c)] / h,
                };
            }
        }
        Discretisation { columns }
    }

    /// `(Phi, G0, G1)` as matrices (the modal form's tests compare its own with them).
    #[cfg(test)]
    pub fn blocks(&self) -> (SystemMatrix, InputMatrix, InputMatrix) {
        let c = &self.columns;
        let phi = SystemMatrix::from_fn(|r, j| c[j][r]);
        let g0 = InputMatrix::from_fn(|r, j| c[STATES + j][r]);
        let g1 = InputMatrix::from_fn(|r, j| c[STATES + INPUTS + j][r]);
        (phi, g0, g1)
    }

    /// One step: `Phi x + G0 u0 + G1 u1`. Whole columns are combined (the row loops
    /// vectorise), and the state part is summed as a shallow tree so the dependency
    /// chain from one step to the next stays a few additions long.
    #[inline(always)]
    pub fn step(&self, x: &State, u0: RoadInput, u1: RoadInput) -> State {
        let c = &self.columns;
        let forced = add(
            &pair(&c[10], u0[0], &c[11], u0[1]),
            &pair(&c[12], u1[0], &c[13], u1[1]),
        );
        let s01 = pair(&c[0], x[0], &c[1], x[1]);
        let s23 = pair(&c[2], x[2], &c[3], x[3]);
        let s45 = pair(&c[4], x[4], &c[5], x[5]);
        let s67 = pair(&c[6], x[6], &c[7], x[7]);
        let s89 = pair(&c[8], x[8], &c[9], x[9]);
        add(
            &add(&add(&s01, &s23), &add(&s45, &s67)),
            &add(&s89, &forced),
        )
    }
}

/// `c . x` over four terms as every grid loop computes it, `c0 x0 + (c1 x1 + (c2 x2 +
/// c3 x3))`: one product and three fused multiply-adds, each rounded once. A block
/// coordinate's update (`p a + (q b + (j0 u0 + j1 u1))`) and each group of a read-out
/// are this sum; the fused loop of [`super::fused`] and the per-form loops of
/// [`super::simulator`] compute both from this one definition, so they round alike and
/// agree bit for bit;
/// `f64::mul_add` is the exactly rounded IEEE operation on every machine (in software
/// where the CPU has no FMA), so results do not depend on the machine.
#[inline(always)]
pub(crate) fn dot4(c: [f64; 4], x: [f64; 4]) -> f64 {
    c[0].mul_add(x[0], c[1].mul_add(x[1], c[2].mul_add(x[2], c[3] * x[3])))
}

/// `c . (z, u)` over the 10 coordinates and the 2 road inputs of a grid point, in three
/// groups of four ([`dot4`]) added as `(g0 + g1) + g2`: the tree of every read-out.
#[inline(always)]
pub(crate) fn read_out(c: impl Fn(usize) -> f64, z: &State, u: RoadInput) -> f64 {
    let group = |j: usize, x: [f64; 4]| dot4([c(j), c(j + 1), c(j + 2), c(j + 3)], x);
    (group(0, [z[0], z[1], z[2], z[3]]) + group(4, [z[4], z[5], z[6], z[7]]))
        + group(8, [z[8], z[9], u[0], u[1]])
}

/// `a * wa + b * wb`, element-wise.
#[inline(always)]
pub(crate) fn pair(a: &State, wa: f64, b: &State, wb: f64) -> State {
    std::array::from_fn(|i| a[i] * wa + b[i] * wb)
}

#[inline(always)]
pub(crate) fn add(a: &State, b: &State) -> State {
    std::array::from_fn(|i| a[i] + b[i])
}

/// The outputs that are linear in the state: seat acceleration and suspension travels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct OutputMap {
    k_ss: f64,
    c_ss: f64,
    m_c: f64,
    r: f64,
    l_1: f64,
    l_2: f64,
}

impl OutputMap {
    pub fn new(p: &Parameters) -> Self {
        OutputMap {
            k_ss: p.k_ss,
            c_ss: p.c_ss,
            m_c: p.m_c,
            r: p.r,
            l_1: p.l_1,
            l_2: p.l_2,
        }
    }

    /// `z_c'' = -F_ss / m_c`, m/s^2.
    #[inline(always)]
    pub fn seat_acceleration(&self, x: &State) -> f64 {
        let seat_deflection = x[0] - x[1] + self.r * x[2];
        let seat_deflection_rate = x[5] - x[6] + self.r * x[7];
        -(self.k_ss * seat_deflection + self.c_ss * seat_deflection_rate) / self.m_c
    }

    /// `d_1 = z_s1 - z_1`, m.
    #[inline(always)]
    pub fn front_travel(&self, x: &State) -> f64 {
        x[1] - self.l_1 * x[2] - x[3]
    }

    /// `d_2 = z_s2 - z_2`, m.
    #[inline(always)]
    pub fn rear_travel(&self, x: &State) -> f64 {
        x[1] + self.l_2 * x[2] - x[4]
    }

    /// The rows `C` of the five objective signals, `signals = C x`.
    pub fn signal_rows(&self) -> SMatrix<f64, 5, STATES> {
        SMatrix::from_fn(|i, j| {
            let unit: State = std::array::from_fn(|k| if k == j { 1.0 } else { 0.0 });
            self.objective_signals(&unit)[i]
        })
    }

    /// The five objective signals in aggregate order `(acc_seat, v_1, v_2, d_1, d_2)`.
    #[inline(always)]
    pub fn objective_signals(&self, x: &State) -> [f64; 5] {
        [
            self.seat_acceleration(x),
            x[8],
            x[9],
            self.front_travel(x),
            self.rear_travel(x),
        ]
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A design with an overdamped seat: two real eigenvalues in one modal block.
    pub(crate) fn overdamped_seat() -> Parameters {
        Parameters {
            k_ss: 50_000.0,
            c_ss: 4_000.0,
            ..Parameters::default()
        }
    }

    fn transpose(m: &[[f64; DOF]; DOF]) -> [[f64; DOF]; DOF] {
        std::array::from_fn(|i| std::array::from_fn(|j| m[j][i]))
    }

    #[test]
    fn stiffness_and_damping_are_symmetric() {
        let p = Parameters {
            r: 0.37,
            ..Parameters::default()
        };
        let m = MechanicalMatrices::new(&p);
        assert_eq!(m.stiffness, transpose(&m.stiffness));
        assert_eq!(m.damping, transpose(&m.damping));
        assert!(
            m.stiffness[0][2] != 0.0 && m.damping[1][2] != 0.0,
            "couplings present"
        );
    }

    /// The force equations of MODEL.md §1.2 written out literally, to check the matrices against.
    fn literal_accelerations(p: &Parameters, x: &State, u: RoadInput) -> [f64; DOF] {
        let [z_c, z_s, th, z_1, z_2, v_c, v_s, om, v_1, v_2] = *x;
        let (z_ps, v_ps) = (z_s - p.r * th, v_s - p.r * om);
        let (z_s1, v_s1) = (z_s - p.l_1 * th, v_s - p.l_1 * om);
        let (z_s2, v_s2) = (z_s + p.l_2 * th, v_s + p.l_2 * om);
        let f_ss = p.k_ss * (z_c - z_ps) + p.c_ss * (v_c - v_ps);
        let f_s1 = p.k_s1 * (z_s1 - z_1) + p.c_s1 * (v_s1 - v_1);
        let f_s2 = p.k_s2 * (z_s2 - z_2) + p.c_s2 * (v_s2 - v_2);
        [
            -f_ss / p.m_c,
            (-f_s1 - f_s2 + f_ss) / p.m_s,
            (p.l_1 * f_s1 - p.l_2 * f_s2 - p.r * f_ss) / p.i_s,
            (f_s1 - p.k_p1 * (z_1 - u[0])) / p.m_1,
            (f_s2 - p.k_p2 * (z_2 - u[1])) / p.m_2,
        ]
    }

    #[test]
    fn state_space_reproduces_the_model_equations() {
        let mut p = Parameters::default();
        (p.c_s1, p.c_s2, p.r) = (700.0, 1900.0, 0.41); // c_s2 != c_s1 catches the paper's typo
        let (a, b) = MechanicalMatrices::new(&p).state_space();
        let x: State = [
            0.01, -0.02, 0.003, 0.004, -0.005, 0.1, -0.2, 0.03, 0.4, -0.5,
        ];
        let u = [0.02, -0.01];
        let dx = a * nalgebra::SVector::from(x) + b * nalgebra::SVector::from(u);
        let expected = literal_accelerations(&p, &x, u);
        for i in 0..DOF {
            assert_eq!(dx[i], x[DOF + i]);
            let tol = 1e-12 * expected[i].abs().max(1.0);
            assert!(
                (dx[DOF + i] - expected[i]).abs() < tol,
                "row {i}: {} vs {}",
                dx[DOF + i],
                expected[i]
            );
        }
        let map = OutputMap::new(&p);
        assert!((map.seat_acceleration(&x) - expected[0]).abs() < 1e-12);
    }

    /// `x' = A x + B u` evaluated with plain arrays, for the RK4 references of the tests.
    pub(crate) fn derivative(a: &SystemMatrix, b: &InputMatrix, x: &State, u: RoadInput) -> State {
        std::array::from_fn(|i| {
            (0..STATES).map(|j| a[(i, j)] * x[j]).sum::<f64>() + b[(i, 0)] * u[0] + b[(i, 1)] * u[1]
        })
    }

    /// One classical RK4 step of `x' = A x + B u(t)` from `t` to `t + h`.
    pub(crate) fn rk4_step(
        a: &SystemMatrix,
        b: &InputMatrix,
        x: &State,
        t: f64,
        h: f64,
        road: &dyn Fn(f64) -> RoadInput,
    ) -> State {
        let add =
            |x: &State, k: &State, s: f64| -> State { std::array::from_fn(|i| x[i] + s * k[i]) };
        let k1 = derivative(a, b, x, road(t));
        let k2 = derivative(a, b, &add(x, &k1, h / 2.0), road(t + h / 2.0));
        let k3 = derivative(a, b, &add(x, &k2, h / 2.0), road(t + h / 2.0));
        let k4 = derivative(a, b, &add(x, &k3, h), road(t + h));
        std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    }

    #[test]
    fn discretisation_is_exact_for_a_linear_input() {
        let p = Parameters::default();
        let (a, b) = MechanicalMatrices::new(&p).state_space();
        let h = 2e-3;
        let step = Discretisation::new(&a, &b, h);
        let x0: State = [
            0.01, -0.02, 0.003, 0.004, -0.005, 0.1, -0.2, 0.03, 0.4, -0.5,
        ];
        let (u0, u1) = ([0.02, -0.01], [0.035, 0.005]);
        let road =
            |t: f64| -> RoadInput { std::array::from_fn(|i| u0[i] + (u1[i] - u0[i]) * t / h) };
        let mut reference = x0;
        let substeps = 200;
        for s in 0..substeps {
            let dt = h / f64::from(substeps);
            reference = rk4_step(&a, &b, &reference, f64::from(s) * dt, dt, &road);
        }
        let exact = step.step(&x0, u0, u1);
        for i in 0..STATES {
            assert!(
                (exact[i] - reference[i]).abs() < 1e-11 * reference[i].abs().max(1e-3),
                "state {i}"
            );
        }
    }
}
