//! Brent's root finder (Brent 1973, as in Numerical Recipes' `zbrent`): inverse quadratic
//! interpolation and secant steps safeguarded by bisection, so it never leaves the bracket
//! and converges superlinearly on smooth functions.

/// Brent's root finder on a bracket `[a, b]` with `f(a) f(b) <= 0` (`fa`, `fb` given),
/// stopping when the half-bracket is below `max(2 eps |t|, rel_tol |t|, abs_tol)`. Strider's event
/// loops use `rel_tol = abs_tol = 0`: the root to a few ulp of time.
pub fn brent(
    mut fun: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    rel_tol: f64,
    abs_tol: f64,
) -> f64 {
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let mut c = a;
    let mut fc = fa;
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if fb * fc > 0.0 {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = (2.0 * f64::EPSILON * b.abs())
            .max(rel_tol * b.abs())
            .max(abs_tol)
            .max(1e-300);
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = fun(b);
    }
    b
}

#[cfg(test)]
mod tests {
    use super::brent;

    #[test]
    fn finds_the_root_of_a_cubic_to_a_few_ulp() {
        let f = |x: f64| x * x * x - 2.0;
        let r = brent(f, 0.0, 2.0, f(0.0), f(2.0), 0.0, 0.0);
        assert!((r - 2f64.cbrt()).abs() <= 4.0 * f64::EPSILON * r, "{r}");
    }

    #[test]
    fn an_endpoint_root_is_returned_as_is_and_tolerances_stop_early() {
        let f = |x: f64| x - 1.0;
        assert_eq!(brent(f, 1.0, 3.0, 0.0, 2.0, 0.0, 0.0), 1.0);
        let g = |x: f64| (x - 0.3).tanh();
        let r = brent(g, 0.0, 1.0, g(0.0), g(1.0), 0.0, 1e-3);
        assert!((r - 0.3).abs() < 1e-3, "{r}");
    }
}
