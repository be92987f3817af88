"""No reference leaks: 10^5 calls through the bindings leave the resident set flat."""

import gc
import os

import numpy as np

import strider


def rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def growth(fn, n=100_000, warmup=10_000):
    for _ in range(warmup):
        fn()
    gc.collect()
    before = rss_bytes()
    for _ in range(n):
        fn()
    gc.collect()
    return rss_bytes() - before


# A leak of one small object per call (a 4-float array is ~130 bytes) would add > 10 MB
# over 10^5 calls; allocator noise stays well under 2 MB.
LIMIT = 2 * 1024 * 1024


def test_stride_and_results_do_not_leak():
    w = strider.SimpleWalker()
    c = w.cycle(hip=-0.3, splay=0.05, hip_rate=1.2)
    x, u = c.x_star, c.u_star
    bad = np.array([-0.3, 0.1, 0.05, 3.0])

    def call():
        s = w.stride(x, u, rtol=1e-6, atol=1e-8)
        s.x_plus
        f = w.stride(bad, u, rtol=1e-6, atol=1e-8).fall
        f.reason
        c.eigenvalues
        c.A

    assert growth(call) < LIMIT


def test_errors_and_callbacks_do_not_leak():
    w = strider.SimpleWalker()
    c = w.cycle(hip=-0.3, splay=0.05, hip_rate=1.2)
    ctrl = strider.Controller.lqr(w, c)
    X = np.tile(c.x_star, (4, 1))

    def call():
        try:
            w.stride([0.0, 1.0, 0.0], u=c.u_star)
        except strider.InvalidInput:
            pass
        ctrl.foot_placement(c.x_star)
        w.strides(X, c.u_star, rtol=1e-4, atol=1e-6, threads=1)["x_plus"]

    assert growth(call) < LIMIT


def test_biped_calls_do_not_leak():
    b = strider.Biped()
    q, v, tau = b.standing_q(), np.zeros(14), np.zeros(8)
    sim = strider.Simulation.from_scenario(b, "stand")

    def call():
        b.aba(q, v, tau)
        sim.q
        sim.contact_forces()

    assert growth(call) < LIMIT
