//! Rosenbrock tableaus in the transformed ("`u`-variable") form of
//! Hairer–Wanner (1996), Sect. IV.7, eq. (7.4'), as used by `rodas.f`:
//!
//! ```text
//! (I/(hγ) - J) u_i = f(t + α_i h, y + Σ_{j<i} a_ij u_j) + Σ_{j<i} (c_ij/h) u_j + h d_i f_t
//! y_new = y + Σ m_i u_i,        error estimate = Σ e_i u_i
//! ```

// Coefficients are kept digit-for-digit as transcribed from the sources.
#![allow(clippy::excessive_precision)]

/// Largest number of stages of any built-in method.
pub const MAX_STAGES: usize = 6;

/// A Rosenbrock method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// RODAS (Hairer & Wanner 1996, `rodas.f` METH = 1): 6 stages, order 4,
    /// embedded order 3, stiffly accurate, L-stable. 6 RHS per step
    /// (+ Jacobian). Default.
    #[default]
    Rodas4,
    /// RODAS3 (Sandu, Verwer, Blom, Spee, Carmichael, Potra 1997,
    /// Atmos. Environ. 31:3459): 4 stages, order 3, embedded order 2,
    /// stiffly accurate, L-stable. 3 RHS per step (+ Jacobian).
    Rodas3,
}

/// Coefficients of a Rosenbrock method (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tableau {
    /// Number of stages.
    pub stages: usize,
    /// Classical order of `y_new`.
    pub order: f64,
    /// Exponent base of the error estimate: the estimate is `O(h^err_order)`.
    pub err_order: f64,
    /// Diagonal `γ`.
    pub gamma: f64,
    /// `a_ij` (strictly lower triangular).
    pub a: [[f64; MAX_STAGES]; MAX_STAGES],
    /// `c_ij` (strictly lower triangular).
    pub c: [[f64; MAX_STAGES]; MAX_STAGES],
    /// Stage times `α_i`.
    pub alpha: [f64; MAX_STAGES],
    /// `d_i = γ_i = Σ_j γ_ij` (coefficient of `h f_t`).
    pub d: [f64; MAX_STAGES],
    /// Solution weights.
    pub m: [f64; MAX_STAGES],
    /// Error weights (`m - m̂`).
    pub e: [f64; MAX_STAGES],
    /// Whether stage `i` needs a new RHS evaluation (else it reuses the
    /// previous stage's value because its stage point is identical).
    pub new_f: [bool; MAX_STAGES],
}

impl Tableau {
    /// Whether the last stage with a new RHS evaluation sits at the step's end
    /// (`α = 1`), so that its RHS is f at (nearly) the step's result: true for both
    /// methods here (stiffly accurate).
    pub const fn ends_at_end(&self) -> bool {
        let mut i = self.stages;
        while i > 1 {
            i -= 1;
            if self.new_f[i] {
                return self.alpha[i] == 1.0;
            }
        }
        false
    }
}

impl Method {
    /// The coefficients of this method, by reference (no copy per call).
    pub const fn coefficients(self) -> &'static Tableau {
        match self {
            Method::Rodas4 => &RODAS4,
            Method::Rodas3 => &RODAS3,
        }
    }

    /// The coefficients of this method (a copy).
    pub const fn tableau(self) -> Tableau {
        *self.coefficients()
    }

    /// RHS evaluations per step attempt, excluding the Jacobian and
    /// `f(t, y)` at the start point.
    pub const fn stage_rhs_evals(self) -> u64 {
        let t = self.tableau();
        let mut n = 0;
        let mut i = 1;
        while i < t.stages {
            if t.new_f[i] {
                n += 1;
            }
            i += 1;
        }
        n
    }
}

// RODAS4: coefficients transcribed from E. Hairer's `rodas.f` (subroutine
// RODCOE, METH = 1), Hairer & Wanner, Solving ODEs II, 2nd ed., Table IV.7.x.
const R4_A21: f64 = 0.1544000000000000e+01;
const R4_A31: f64 = 0.9466785280815826e+00;
const R4_A32: f64 = 0.2557011698983284e+00;
const R4_A41: f64 = 0.3314825187068521e+01;
const R4_A42: f64 = 0.2896124015972201e+01;
const R4_A43: f64 = 0.9986419139977817e+00;
const R4_A51: f64 = 0.1221224509226641e+01;
const R4_A52: f64 = 0.6019134481288629e+01;
const R4_A53: f64 = 0.1253708332932087e+02;
const R4_A54: f64 = -0.6878860361058950e+00;
const R4_C21: f64 = -0.5668800000000000e+01;
const R4_C31: f64 = -0.2430093356833875e+01;
const R4_C32: f64 = -0.2063599157091915e+00;
const R4_C41: f64 = -0.1073529058151375e+00;
const R4_C42: f64 = -0.9594562251023355e+01;
const R4_C43: f64 = -0.2047028614809616e+02;
const R4_C51: f64 = 0.7496443313967647e+01;
const R4_C52: f64 = -0.1024680431464352e+02;
const R4_C53: f64 = -0.3399990352819905e+02;
const R4_C54: f64 = 0.1170890893206160e+02;
const R4_C61: f64 = 0.8083246795921522e+01;
const R4_C62: f64 = -0.7981132988064893e+01;
const R4_C63: f64 = -0.3152159432874371e+02;
const R4_C64: f64 = 0.1631930543123136e+02;
const R4_C65: f64 = -0.6058818238834054e+01;

const RODAS4: Tableau = Tableau {
    stages: 6,
    order: 4.0,
    err_order: 4.0,
    gamma: 0.25,
    a: [
        [0.0; 6],
        [R4_A21, 0.0, 0.0, 0.0, 0.0, 0.0],
        [R4_A31, R4_A32, 0.0, 0.0, 0.0, 0.0],
        [R4_A41, R4_A42, R4_A43, 0.0, 0.0, 0.0],
        [R4_A51, R4_A52, R4_A53, R4_A54, 0.0, 0.0],
        [R4_A51, R4_A52, R4_A53, R4_A54, 1.0, 0.0],
    ],
    c: [
        [0.0; 6],
        [R4_C21, 0.0, 0.0, 0.0, 0.0, 0.0],
        [R4_C31, R4_C32, 0.0, 0.0, 0.0, 0.0],
        [R4_C41, R4_C42, R4_C43, 0.0, 0.0, 0.0],
        [R4_C51, R4_C52, R4_C53, R4_C54, 0.0, 0.0],
        [R4_C61, R4_C62, R4_C63, R4_C64, R4_C65, 0.0],
    ],
    alpha: [0.0, 0.386, 0.21, 0.63, 1.0, 1.0],
    d: [
        0.2500000000000000e+00,
        -0.1043000000000000e+00,
        0.1035000000000000e+00,
        -0.3620000000000023e-01,
        0.0,
        0.0,
    ],
    m: [R4_A51, R4_A52, R4_A53, R4_A54, 1.0, 1.0],
    e: [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
    new_f: [true; 6],
};

// RODAS3: Sandu et al. (1997), in the form of the KPP/FATODE Rosenbrock
// integrators (ros_A, ros_C, ros_M, ros_E, ros_Alpha, ros_Gamma).
const RODAS3: Tableau = Tableau {
    stages: 4,
    order: 3.0,
    err_order: 3.0,
    gamma: 0.5,
    a: [
        [0.0; 6],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [2.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0; 6],
        [0.0; 6],
    ],
    c: [
        [0.0; 6],
        [4.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, -1.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, -1.0, -8.0 / 3.0, 0.0, 0.0, 0.0],
        [0.0; 6],
        [0.0; 6],
    ],
    alpha: [0.0, 0.0, 1.0, 1.0, 0.0, 0.0],
    d: [0.5, 1.5, 0.0, 0.0, 0.0, 0.0],
    m: [2.0, 0.0, 1.0, 1.0, 0.0, 0.0],
    e: [0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
    new_f: [true, false, true, true, false, false],
};
