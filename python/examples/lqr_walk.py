"""Notebook-style example: find a limit cycle, design an LQR with python-control from
Strider's exact A and B, walk it with the design as a Python controller, and plot.

    python python/examples/lqr_walk.py [--out out/python_example]

Cells are separated by `# %%` (run them one by one in Jupyter or VS Code, or the file as a
script). Needs: strider, numpy, control (python-control), matplotlib.
"""

# %% Imports and the walker
import argparse
import pathlib

import control
import matplotlib

matplotlib.use("Agg")  # a script writes files; a notebook can drop this line
import matplotlib.pyplot as plt
import numpy as np

import strider

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default="out/python_example", help="folder for the figures")
parser.add_argument("--steps", type=int, default=40, help="steps per walk")
args, _ = parser.parse_known_args()
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)

walker = strider.SimpleWalker(leg_length=1.0, gravity=9.81, mass=1.0)

# %% A limit cycle and its exact linearization
cycle = walker.cycle(hip=-0.3, splay=0.05, hip_rate=1.2)
A, B = cycle.A, cycle.B
print(f"cycle: step time {cycle.step_time:.4f} s, speed {cycle.speed:.3f} m/s, width {cycle.step_width:.3f} m")
print("eigenvalues of A:", np.round(cycle.eigenvalues, 6))
print(f"lambda = {cycle.lambda_.real:.4f}: laterally unstable open loop")

# %% LQR with python-control on the controllable part
# The balanced push-off keeps the energy invariant, so A's eigenvalue 1 is uncontrollable
# and the full Riccati equation has no stabilizing solution. Split the state space as a
# Kalman decomposition does: an orthonormal basis T of the controllable subspace (left
# singular vectors of [B, AB, A^2B, A^3B]), design there, map back.
C = np.hstack([np.linalg.matrix_power(A, k) @ B for k in range(4)])
U, s, _ = np.linalg.svd(C)
r = int(np.sum(s > 1e-7 * s[0]))
T = U[:, :r]
Ac, Bc = T.T @ A @ T, T.T @ B
Kc, _, _ = control.dlqr(Ac, Bc, np.eye(r), np.eye(2))
K = Kc @ T.T
print(f"controllable dimension {r}; K from control.dlqr:\n{np.round(K, 6)}")
closed = np.linalg.eigvals(A - B @ K)
print("closed-loop eigenvalues:", np.round(np.sort_complex(closed), 6))

# Strider's own design (strider.design_lqr) solves the same reduced problem; it maps back
# along the uncontrollable (energy) eigenvector instead of orthogonally, so the gains differ
# only in how they act on the energy, which no placement changes: on the controllable
# subspace, and in the closed-loop spectrum, the two agree.
ref = strider.design_lqr(walker, cycle, q=1.0, r=1.0)
on_controllable = np.max(np.abs((K - ref.K) @ T))
print(f"max |(K - K_strider) T| = {on_controllable:.2e} (on the controllable subspace)")
assert on_controllable < 1e-6
assert np.allclose(np.sort_complex(closed), np.sort_complex(ref.closed_loop_eigenvalues), atol=1e-6)


# %% The design as a Python controller, walked with noise and a sideways push
def lqr(x):
    """u_k = u* - K (x_k - x*), x_k the state at the start of step k."""
    return np.clip(cycle.u_star - K @ (x - cycle.x_star), -1.5, 1.5)


disturbances = dict(start=cycle, perturb=(0.0, 0.02), noise=0.002, seed=7, push=(10, 0.3, 0.03))
walks = {
    "open loop": strider.walk(walker, strider.Controller.open(cycle), args.steps, **disturbances),
    "LQR (python-control)": strider.walk(walker, lqr, args.steps, **disturbances),
}
for name, w in walks.items():
    print(f"{name}: {w.steps_taken} of {args.steps} steps" + (f", fell: {w.fall.description}" if w.fall else ""))
assert walks["LQR (python-control)"].fall is None

# %% Plots: step-to-step states and the foot placements
fig, axes = plt.subplots(2, 2, figsize=(11, 7), constrained_layout=True)
labels = ["phi_hip_dot (rad/s)", "phi_splay (rad)", "phi_splay_dot (rad/s)"]
for name, w in walks.items():
    st = w.steps
    k = st["k"]
    for ax, j, lab in zip(axes.flat[:3], (1, 2, 3), labels):
        ax.plot(k, st["x_start"][:, j], marker="o", ms=3, label=name)
        ax.set_xlabel("step k")
        ax.set_ylabel(lab)
    axes[1, 1].plot(k, st["u"][:, 1], marker="o", ms=3, label=name)
for ax, j in zip(axes.flat[:3], (1, 2, 3)):
    ax.axhline(cycle.x_star[j], color="grey", lw=0.8, ls="--")
axes[1, 1].axhline(cycle.u_star[1], color="grey", lw=0.8, ls="--")
axes[1, 1].set_xlabel("step k")
axes[1, 1].set_ylabel("foot placement u2 (rad)")
axes[0, 0].legend()
fig.suptitle("Simple walker: open loop vs LQR designed with control.dlqr on Strider's exact A, B")
fig.savefig(out / "lqr_walk.png", dpi=110)

fig, ax = plt.subplots(figsize=(9, 3.6), constrained_layout=True)
t = np.linspace(0, 2 * np.pi, 200)
ax.plot(np.cos(t), np.sin(t), color="grey", lw=0.8)
ev = cycle.eigenvalues
ax.plot(ev.real, ev.imag, "x", ms=10, label="open loop")
ax.plot(closed.real, closed.imag, "o", label="closed loop (LQR)")
ax.set_xlim(-4.5, 1.5)
ax.set_aspect("equal")
ax.set_xlabel("Re")
ax.set_ylabel("Im")
ax.legend()
ax.set_title("Eigenvalues of the stride map's linearization")
fig.savefig(out / "eigenvalues.png", dpi=110)
print(f"wrote {out / 'lqr_walk.png'} and {out / 'eigenvalues.png'}")
