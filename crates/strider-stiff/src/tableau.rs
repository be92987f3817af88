//! Rosenbrock tableaux in the transformed ("u") form of Hairer & Wanner, Solving ODEs II,
//! §IV.7, eq. (7.25), which avoids a matrix–vector product with `J` per stage:
//!
//! ```text
//! (I/(γh) − J) u_i = f(t + c_i h, y + Σ_{j<i} a_ij u_j) + Σ_{j<i} (C_ij / h) u_j + h d_i ∂f/∂t
//! y_new = y + Σ m_i u_i,    error estimate = Σ e_i u_i
//! ```

/// Which method to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// RODAS4 (Hairer & Wanner): 6 stages, order 4, embedded order 3, L-stable, stiffly
    /// accurate, own order-3 dense output. Needs the exact Jacobian; the Jacobian is
    /// formed at every step.
    Rodas4,
    /// ROS34PW2 (Rang & Angermann 2005): W-method, 4 stages, order 3, embedded order 2,
    /// L-stable, stiffly accurate. Keeps its order with an approximate or outdated
    /// Jacobian, so the Jacobian (and its LU) are reused across steps
    /// (see [`Options::jacobian_max_age`](crate::Options::jacobian_max_age)).
    /// Dense output: cubic Hermite from the step ends.
    Ros34pw2,
    /// Radau IIA of order 5 (Hairer & Wanner, Solving ODEs II, §IV.8; the method of their
    /// RADAU5): 3-stage collocation, L-stable, stiffly accurate, stage order 3. Fully
    /// implicit: each step solves the collocation system by simplified Newton iterations
    /// on the transformed system, one real and one complex factorization of the size of
    /// the state; the Jacobian and the factors are kept across steps while Newton
    /// converges fast. Error estimate of order 3; dense output: the collocation
    /// polynomial (cubic). See [`crate::Options`] for its Newton and reuse settings.
    Radau5,
}

impl Method {
    /// Classical order of the method (of the propagated solution).
    pub fn order(self) -> usize {
        match self {
            Method::Rodas4 => 4,
            Method::Ros34pw2 => 3,
            Method::Radau5 => 5,
        }
    }

    /// Number of stages (Rosenbrock: each costs one RHS evaluation and one linear solve;
    /// Radau5: each Newton iteration costs one RHS evaluation per stage).
    pub fn stages(self) -> usize {
        match self {
            Method::Rodas4 => 6,
            Method::Ros34pw2 => 4,
            Method::Radau5 => 3,
        }
    }

    /// All methods, in the order of their names.
    pub const ALL: [Method; 3] = [Method::Rodas4, Method::Ros34pw2, Method::Radau5];

    /// The method's name (as in the CLI's `--method` and the configs: `rodas4`,
    /// `ros34pw2`, `radau5`).
    pub fn name(self) -> &'static str {
        match self {
            Method::Rodas4 => "rodas4",
            Method::Ros34pw2 => "ros34pw2",
            Method::Radau5 => "radau5",
        }
    }

    /// Whether the method is a W-method (tolerates an approximate Jacobian).
    pub fn is_w_method(self) -> bool {
        matches!(self, Method::Ros34pw2)
    }
}

/// Dense output formula of a method.
#[derive(Clone, Debug)]
pub(crate) enum DenseKind {
    /// `y(θ) = (1−θ) y0 + θ (y1 + (1−θ)(q1 + θ q2))` with `q1 = Σ h2_j u_j`, `q2 = Σ h3_j u_j`.
    Own { h2: Vec<f64>, h3: Vec<f64> },
    /// Cubic Hermite from `y0, f0, y1, f1`.
    Hermite,
    /// `y(θ) = y0 + θ (q1 + θ (q2 + θ q3))`: the collocation polynomial (Radau IIA).
    Collocation,
}

#[derive(Clone, Debug)]
pub(crate) struct Tableau {
    pub s: usize,
    pub gamma: f64,
    /// Strictly lower triangular, row-major `a[i][j]`, `j < i`.
    pub a: Vec<Vec<f64>>,
    pub cm: Vec<Vec<f64>>,
    pub c: Vec<f64>,
    pub d: Vec<f64>,
    pub m: Vec<f64>,
    pub e: Vec<f64>,
    /// Exponent denominator for the controller: min(order, embedded order) + 1.
    pub err_exp: f64,
    pub dense: DenseKind,
}

impl Tableau {
    /// The Rosenbrock tableau of `method`; `None` for a method of another family.
    pub fn new(method: Method) -> Option<Tableau> {
        match method {
            Method::Rodas4 => Some(rodas4()),
            Method::Ros34pw2 => Some(ros34pw2()),
            Method::Radau5 => None,
        }
    }
}

/// RODAS4 coefficients in transformed form (Hairer & Wanner, Solving ODEs II, 2nd ed.,
/// §VI.4), the values distributed with Hairer's Fortran `rodas.f` (16 digits).
/// Stage 5 is evaluated at `y + Σ a_5j u_j`, stage 6 at that plus `u_5`; the solution
/// adds `u_6` again, and `u_6` is the error estimate (stiffly accurate embedding).
fn rodas4() -> Tableau {
    let gamma = 0.25;
    let a21 = 1.544;
    let (a31, a32) = (0.946_678_528_081_582_6, 0.255_701_169_898_328_4);
    let (a41, a42, a43) = (
        3.314_825_187_068_521,
        2.896_124_015_972_201,
        0.998_641_913_997_781_7,
    );
    let (a51, a52, a53, a54) = (
        1.221_224_509_226_641,
        6.019_134_481_288_629,
        12.537_083_329_320_87,
        -0.687_886_036_105_895,
    );
    let a = vec![
        vec![],
        vec![a21],
        vec![a31, a32],
        vec![a41, a42, a43],
        vec![a51, a52, a53, a54],
        vec![a51, a52, a53, a54, 1.0],
    ];
    let cm = vec![
        vec![],
        vec![-5.6688],
        vec![-2.430_093_356_833_875, -0.206_359_915_709_191_5],
        vec![
            -0.107_352_905_815_137_5,
            -9.594_562_251_023_355,
            -20.470_286_148_096_16,
        ],
        vec![
            7.496_443_313_967_647,
            -10.246_804_314_643_52,
            -33.999_903_528_199_05,
            11.708_908_932_061_6,
        ],
        vec![
            8.083_246_795_921_522,
            -7.981_132_988_064_893,
            -31.521_594_328_743_71,
            16.319_305_431_231_36,
            -6.058_818_238_834_054,
        ],
    ];
    let c = vec![0.0, 0.386, 0.21, 0.63, 1.0, 1.0];
    let d = vec![0.25, -0.1043, 0.1035, -0.036_200_000_000_000_23, 0.0, 0.0];
    let m = vec![a51, a52, a53, a54, 1.0, 1.0];
    let e = vec![0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let h2 = vec![
        10.126_235_083_445_86,
        -7.487_995_877_610_167,
        -34.800_918_615_557_47,
        -7.992_771_707_568_823,
        1.025_137_723_295_662,
        0.0,
    ];
    let h3 = vec![
        -0.676_280_339_280_125_3,
        6.087_714_651_680_015,
        16.430_843_208_924_78,
        24.767_225_114_183_86,
        -6.594_389_125_716_872,
        0.0,
    ];
    Tableau {
        s: 6,
        gamma,
        a,
        cm,
        c,
        d,
        m,
        e,
        err_exp: 4.0,
        dense: DenseKind::Own { h2, h3 },
    }
}

/// ROS34PW2 of Rang & Angermann, "New Rosenbrock W-methods of order 3 for partial
/// differential algebraic equations of index 1", BIT 45 (2005), given there in the
/// classical (α, Γ, b, b̂) form; converted here to the transformed form by
/// `a = α Γ⁻¹`, `C = diag(1/γ) − Γ⁻¹`, `m = bᵀ Γ⁻¹`, `e = (b − b̂)ᵀ Γ⁻¹`, `d_i = Σ_j Γ_ij`,
/// `c_i = Σ_j α_ij` (Hairer & Wanner II, §IV.7).
fn ros34pw2() -> Tableau {
    let g = 0.435_866_521_508_459;
    let alpha = [
        [0.0, 0.0, 0.0, 0.0],
        [0.871_733_043_016_918, 0.0, 0.0, 0.0],
        [0.844_570_600_153_694_2, -0.112_990_642_364_841_8, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ];
    let big_gamma = [
        [g, 0.0, 0.0, 0.0],
        [-0.871_733_043_016_918, g, 0.0, 0.0],
        [-0.903_380_570_130_440_8, 0.054_180_672_388_095_33, g, 0.0],
        [
            0.242_123_807_060_953_5,
            -1.223_250_583_904_514_7,
            0.545_260_255_335_102_1,
            g,
        ],
    ];
    let b = [
        0.242_123_807_060_953_5,
        -1.223_250_583_904_514_7,
        1.545_260_255_335_102,
        g,
    ];
    let b_hat = [
        0.378_109_031_458_193_7,
        -0.096_042_292_212_423_18,
        0.5,
        0.217_933_260_754_229_5,
    ];
    from_classical(&alpha, &big_gamma, &b, &b_hat, 3.0)
}

/// Converts a classical Rosenbrock tableau (4 stages) to the transformed form.
fn from_classical(
    alpha: &[[f64; 4]; 4],
    big_gamma: &[[f64; 4]; 4],
    b: &[f64; 4],
    b_hat: &[f64; 4],
    err_exp: f64,
) -> Tableau {
    const S: usize = 4;
    let gamma = big_gamma[0][0];
    // Inverse of the lower-triangular Γ by forward substitution.
    #[allow(clippy::needless_range_loop)] // index form mirrors the formulas
    let inv = {
        let mut inv = [[0.0; S]; S];
        for col in 0..S {
            for i in 0..S {
                let mut acc = if i == col { 1.0 } else { 0.0 };
                for k in 0..i {
                    acc -= big_gamma[i][k] * inv[k][col];
                }
                inv[i][col] = acc / big_gamma[i][i];
            }
        }
        inv
    };
    let mut a = vec![Vec::new(); S];
    let mut cm = vec![Vec::new(); S];
    let mut c = vec![0.0; S];
    let mut d = vec![0.0; S];
    #[allow(clippy::needless_range_loop)]
    for i in 0..S {
        for j in 0..i {
            let aij: f64 = (0..S).map(|k| alpha[i][k] * inv[k][j]).sum();
            a[i].push(aij);
            cm[i].push(-inv[i][j]);
        }
        c[i] = alpha[i].iter().sum();
        d[i] = big_gamma[i].iter().sum();
    }
    let m: Vec<f64> = (0..S)
        .map(|j| (0..S).map(|k| b[k] * inv[k][j]).sum())
        .collect();
    let e: Vec<f64> = (0..S)
        .map(|j| (0..S).map(|k| (b[k] - b_hat[k]) * inv[k][j]).sum())
        .collect();
    Tableau {
        s: S,
        gamma,
        a,
        cm,
        c,
        d,
        m,
        e,
        err_exp,
        dense: DenseKind::Hermite,
    }
}
