//! The feedback law the step-to-step controllers share: `u* - K (x - x*)` on the two
//! splays, blended between the two family members around the aligner's stiffness and
//! clamped, read in the right-stance view of the state.

use nalgebra::{DMatrix, DVector};
use strider_biped::layout::mirror_state;
use strider_biped::Side;

use crate::controller::WalkingController;

/// A matrix as rows (the stored families' JSON layout).
pub fn to_rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

/// A matrix from rows (the stored families' JSON layout).
pub fn from_rows(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let n = rows.len();
    let m = rows.first().map_or(0, |r| r.len());
    DMatrix::from_fn(n, m, |i, j| rows[i][j])
}

/// Where aligner stiffness `kp` falls among `n` levels of stiffness `kp_of(i)`
/// (increasing): the lower and upper level and the weight of the upper, for a linear
/// blend; outside the levels, the nearest one.
pub(crate) fn kp_blend(n: usize, kp_of: impl Fn(usize) -> f64, kp: f64) -> (usize, usize, f64) {
    let i = (0..n).position(|i| kp_of(i) > kp).unwrap_or(n);
    if i == 0 {
        (0, 0, 0.0)
    } else if i >= n {
        (n - 1, n - 1, 0.0)
    } else {
        let (a, b) = (kp_of(i - 1), kp_of(i));
        (i - 1, i, (kp - a) / (b - a))
    }
}

/// The linear law `u* - K (x - x*)` of the two splays.
pub(crate) fn feedback(
    u_star: [f64; 2],
    gain: &[Vec<f64>],
    x: &DVector<f64>,
    x_star: &[f64],
) -> [f64; 2] {
    let mut u = u_star;
    for (r, row) in gain.iter().enumerate() {
        u[r] -= row
            .iter()
            .zip(x.iter().zip(x_star))
            .map(|(k, (a, b))| k * (a - b))
            .sum::<f64>();
    }
    u
}

/// `(1 - w) a + w b`, each splay clamped to `range`.
pub(crate) fn blend_clamped(a: [f64; 2], b: [f64; 2], w: f64, range: (f64, f64)) -> [f64; 2] {
    let (min, max) = range;
    [
        (a[0] * (1.0 - w) + b[0] * w).clamp(min, max),
        (a[1] * (1.0 - w) + b[1] * w).clamp(min, max),
    ]
}

/// The state as the families see it, a right-stance one (mirrored when the left leg
/// stands), and the swing side it stands for.
pub(crate) fn right_stance_view(y: &[f64], stance: Side) -> (Vec<f64>, Side) {
    match stance {
        Side::Right => (y.to_vec(), Side::Left),
        Side::Left => (mirror_state(y), Side::Right),
    }
}

/// Sets the swing and stance splay setpoints `u` for the swing leg `swing`.
pub(crate) fn set_splays(ctrl: &mut WalkingController, swing: Side, u: [f64; 2]) {
    ctrl.splay_setpoints[swing.index()] = u[0];
    ctrl.splay_setpoints[swing.other().index()] = u[1];
}
