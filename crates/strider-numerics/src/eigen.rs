//! Eigenvalues in one order, and the spectral radius.

use nalgebra::DMatrix;

/// Eigenvalues `[re, im]` of a square matrix, sorted by decreasing modulus; among equal
/// moduli (a conjugate pair) the larger imaginary part comes first.
pub fn sorted_eigenvalues(m: &DMatrix<f64>) -> Vec<[f64; 2]> {
    let mut ev: Vec<[f64; 2]> = m
        .complex_eigenvalues()
        .iter()
        .map(|c| [c.re, c.im])
        .collect();
    ev.sort_by(|p, q| {
        let (mp, mq) = (p[0].hypot(p[1]), q[0].hypot(q[1]));
        mq.total_cmp(&mp).then(q[1].total_cmp(&p[1]))
    });
    ev
}

/// The largest modulus among `eigenvalues` (`[re, im]`, any order); 0 for none.
pub fn spectral_radius(eigenvalues: &[[f64; 2]]) -> f64 {
    eigenvalues
        .iter()
        .map(|e| e[0].hypot(e[1]))
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rotation_and_a_scaling_sort_by_modulus_then_imaginary_part() {
        // Blocks: 0.5 (real), a rotation by 0.3 rad scaled by 2 (pair 2 e^{+-0.3i}), -3.
        let (c, s) = (2.0 * 0.3f64.cos(), 2.0 * 0.3f64.sin());
        let m = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.5, 0.0, 0.0, 0.0, //
                0.0, c, -s, 0.0, //
                0.0, s, c, 0.0, //
                0.0, 0.0, 0.0, -3.0,
            ],
        );
        let ev = sorted_eigenvalues(&m);
        assert!((ev[0][0] + 3.0).abs() < 1e-14 && ev[0][1] == 0.0);
        assert!(ev[1][1] > 0.0 && (ev[1][1] + ev[2][1]).abs() < 1e-14);
        assert!((ev[1][0].hypot(ev[1][1]) - 2.0).abs() < 1e-14);
        assert!((ev[3][0] - 0.5).abs() < 1e-14);
        assert_eq!(spectral_radius(&ev), ev[0][0].hypot(ev[0][1]));
        assert_eq!(spectral_radius(&[]), 0.0);
    }
}
