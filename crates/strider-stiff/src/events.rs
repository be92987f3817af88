//! Event detection between step ends and location on the dense output, shared by every
//! method's driver.

use nalgebra::DVector;

use crate::outcome::{Dense, Stats};
use crate::system::{Crossing, StiffSystem};

/// Event-function values at the last step end and scratch buffers.
pub(crate) struct EventState {
    ne: usize,
    g_prev: Vec<f64>,
    g_new: Vec<f64>,
    g_tmp: Vec<f64>,
    /// Scratch state for the event functions.
    y: DVector<f64>,
}

impl EventState {
    pub(crate) fn new(ne: usize, n: usize) -> Self {
        EventState {
            ne,
            g_prev: vec![0.0; ne],
            g_new: vec![0.0; ne],
            g_tmp: vec![0.0; ne],
            y: DVector::zeros(n),
        }
    }

    /// Evaluates the event functions at the start `(t, y)`.
    pub(crate) fn start<S: StiffSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &DVector<f64>,
        stats: &mut Stats,
    ) {
        if self.ne > 0 {
            stats.event_evals += 1;
            sys.events(t, y, &mut self.g_prev);
        }
    }

    /// After an accepted step `[t_a, t_b]` whose dense output is `dense` (end state
    /// `dense.y1`): the earliest matching crossing `(index, direction, t)`, located by
    /// Brent's method to `tol` and moved to the root's far side (see [`crate::Stop::Event`]).
    pub(crate) fn check<S: StiffSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        dense: &Dense,
        t_a: f64,
        t_b: f64,
        tol: f64,
        stats: &mut Stats,
    ) -> Option<(usize, Crossing, f64)> {
        if self.ne == 0 {
            return None;
        }
        stats.event_evals += 1;
        sys.events(t_b, &dense.y1, &mut self.g_new);
        let mut best: Option<(usize, Crossing, f64)> = None;
        for i in 0..self.ne {
            let (ga, gb) = (self.g_prev[i], self.g_new[i]);
            let crossed = (ga < 0.0 && gb >= 0.0) || (ga > 0.0 && gb <= 0.0);
            if !crossed || !sys.event_direction(i).accepts(ga, gb) {
                continue;
            }
            let dir = if gb > ga {
                Crossing::Rising
            } else {
                Crossing::Falling
            };
            let (y, g) = (&mut self.y, &mut self.g_tmp);
            let mut root = {
                let mut gfun = |t: f64| {
                    dense.eval(t, y);
                    stats.event_evals += 1;
                    sys.events(t, y, g);
                    g[i]
                };
                strider_numerics::brent(&mut gfun, t_a, t_b, ga, gb, 4.0 * f64::EPSILON, tol)
            };
            // Move to the far side of the root (at most a few `tol`) so that a restart
            // from the returned state sees the new sign.
            let mut step = 0.5 * tol;
            for _ in 0..8 {
                if root >= t_b {
                    root = t_b;
                    break;
                }
                dense.eval(root, y);
                stats.event_evals += 1;
                sys.events(root, y, g);
                let on_far_side = if ga < 0.0 { g[i] >= 0.0 } else { g[i] <= 0.0 };
                if on_far_side {
                    break;
                }
                root = (root + step).min(t_b);
                step *= 2.0;
            }
            if best.is_none_or(|(_, _, tb)| root < tb) {
                best = Some((i, dir, root));
            }
        }
        std::mem::swap(&mut self.g_prev, &mut self.g_new);
        best
    }
}
