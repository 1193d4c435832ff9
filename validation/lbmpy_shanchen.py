#!/usr/bin/env python3
"""Two-component Shan-Chen D3Q19 LBM from lbmpy/pystencils kernels: a physics and speed peer for
the project's C++ Shan-Chen model. Lattice units, periodic box, components s = A, B.

Model (exactly this): rho_s = sum_i f_si; psi_s = 1 - exp(-rho_s) (psi='exp', rho0 = 1) or rho_s
('linear'); F_s(x) = -psi_s(x) sum_s' G[s][s'] sum_i w_i psi_s'(x + c_i) c_i, w = 1/3, 1/18, 1/36;
one barycentric u = sum_s (sum_i f_si c_i + F_s/2) / sum_s rho_s; BGK per component,
f_si += -(f_si - f_eq_i(rho_s, u))/tau_s + (1 - 1/(2 tau_s)) w_i [3(c_i - u) + 9(c_i.u) c_i].F_s
(second-order compressible f_eq; Guo forcing with the common u). Functions take G = G_AB.
A step: (1) density kernel: rho_s, psi_s, total sum_i f c from the local populations; (2) psi
ghost-layer copy (periodic); (3) force kernel: F_A, F_B, u; (4) per component a fused collide +
push-stream kernel (Method.SRT, ForceModel.GUO, velocity_input = our u, which replaces lbmpy's
own F/2 velocity shift; zero_centered=False so f itself is stored); (5) swap, and copy of the
pushed ghost-layer populations (LBMPeriodicityHandling). Streaming order: collide then stream
("push"): the stored populations are post-stream, pre-collision, so sum_i f_si of the stored
state is exactly the density the next force uses; every reported rho, p, u is that state.

lbmpy's tutorial 09_tutorial_shanchen_twocomponent (D2Q9) has the same force, psi, Guo term and
barycentric u in f_eq and the force term, but lags the F/2 in u by one step: it builds u from
the u_s that the previous step's stream-with-output kernel wrote, shifted by that step's F_s,
so u^n = (j^n + F^{n-1}/2)/rho^n where ours uses F^n. Same equilibria, different transients.
It also collides and streams in separate kernels and evaluates exp 9x per cell for the force.

Phase separation needs G^2 psi_A psi_A' psi_B psi_B' > 1 (continuum spinodal: zero diffusive
flux of each component makes Phi(rho_A) + G psi_B and Phi(rho_B) + G psi_A uniform, Phi' =
1/psi). For psi='exp' psi psi' <= 1/4, so G_AB <= 4 never separates; for 'linear' G^2 rho_A
rho_B > 1. Pressure p = c_s^2 sum_s rho_s + (c_s^2/2) sum_ss' G_ss' psi_s psi_s'. Flat interface:
the lattice tensor P = c_s^2 sum rho_s I + (1/2) sum_ss' G_ss' psi_s(x) sum_i w_i psi_s'(x+c_i)
c_i c_i has P_zz uniform to round-off in the LB steady state (p_normal_rel_spread) and, on D3Q19,
P_zz - P_xx = (1/18) sum_ss' G_ss' psi_s(z) (psi_s'(z+1) - 2 psi_s'(z) + psi_s'(z-1)); sigma_mech
is half its sum over z. P_T is a convention: laplace() is the independent check.

    python3 validation/lbmpy_shanchen.py flat --G 4.5             # --psi linear, --n, --steps
    python3 validation/lbmpy_shanchen.py droplet --G 3.6 --psi linear --R 12
    python3 validation/lbmpy_shanchen.py laplace --G 3.6 --psi linear --radii 8 12 16 20
    python3 validation/lbmpy_shanchen.py bench --n 64 --threads 1
Each prints one JSON line. Needs lbmpy 2.0 / pystencils 2.0 and g++ (pystencils' JIT).
"""
import argparse
import json
import os
import statistics
import sys
import time

import numpy as np

CS2 = 1.0 / 3.0


class ShanChen:
    """Fields, kernels and time step of the two-component model on a periodic box `shape`."""

    def __init__(self, shape, G, tau_a=1.0, tau_b=1.0, psi="exp", threads=1):
        import pystencils as ps
        import sympy as sp
        from lbmpy import (ForceModel, LBMConfig, LBMOptimisation, LBStencil, Method, Stencil,
                           create_lb_function)
        from lbmpy.advanced_streaming import LBMPeriodicityHandling

        # G: G_AB as a number (G_AA = G_BB = 0) or a full symmetric 2 x 2 matrix
        self.G = np.asarray(G, float) if np.ndim(G) == 2 else np.array([[0.0, G], [G, 0.0]])
        st = LBStencil(Stencil.D3Q19)
        self.w = np.array([(1 / 3, 1 / 18, 1 / 36)[sum(map(abs, d))] for d in st])
        dh = self.dh = ps.create_data_handling(shape, periodicity=True, default_target=ps.Target.CPU)
        fa, fb = (dh.add_array(n, values_per_cell=19, layout="fzyx") for n in ("fA", "fB"))
        for n in ("fA", "fB"):
            dh.add_array_like(n + "_tmp", n)
        rho, psi_f, j, u, force = (dh.add_array(n, values_per_cell=q)
                                   for n, q in (("rho", 2), ("psi", 2), ("j", 3), ("u", 3), ("F", 6)))

        config = ps.CreateKernelConfig(target=ps.Target.CPU, ghost_layers=1)
        if threads > 1:
            config.cpu.openmp.enable = True
            config.cpu.openmp.num_threads = threads
        A = ps.Assignment

        # (1) density kernel: local populations are post-stream (push), nothing to pull.
        dens = [A(rho.center(s), sum(f.center(i) for i in range(19))) for s, f in enumerate((fa, fb))]
        dens += [A(psi_f.center(s), 1 - sp.exp(-rho.center(s)) if psi == "exp" else rho.center(s))
                 for s in range(2)]
        dens += [A(j.center(a), sum(d[a] * (fa.center(i) + fb.center(i)) for i, d in enumerate(st) if d[a]))
                 for a in range(3)]
        self.k_density = ps.create_kernel(dens, config=config).compile()

        # (3) force + barycentric velocity kernel; psi at x + c_i comes from the ghost-layer copy.
        def grad(t, a):                    # sum_i w_i psi_t(x + c_i) c_ia
            return sum(wi * d[a] * psi_f[tuple(d)](t) for d, wi in zip(st, self.w) if d[a])
        fk = [A(force.center(3 * s + a), -psi_f.center(s) * sum(self.G[s, t] * grad(t, a)
                                                                 for t in range(2) if self.G[s, t]))
              for s in range(2) for a in range(3)]
        fk += [A(u.center(a), (j.center(a) + (force.center(a) + force.center(3 + a)) / 2)
                 / (rho.center(0) + rho.center(1))) for a in range(3)]
        self.k_force = ps.create_kernel(fk, config=config).compile()

        # (4) per-component fused collide + push-stream; equilibrium and Guo use our u.
        self.k_collide = []
        for s, (f, tau) in enumerate(((fa, tau_a), (fb, tau_b))):
            cfg = LBMConfig(stencil=st, method=Method.SRT, relaxation_rate=1.0 / tau, compressible=True,
                            zero_centered=False,  # store f itself, not f - w_i (lbmpy's default)
                            force_model=ForceModel.GUO, force=[force.center(3 * s + a) for a in range(3)],
                            velocity_input=u, streaming_pattern="push")
            opt = LBMOptimisation(symbolic_field=f, symbolic_temporary_field=dh.fields[f.name + "_tmp"],
                                  cse_global=True)
            self.k_collide.append(create_lb_function(lbm_config=cfg, lbm_optimisation=opt, config=config))

        self.sync_psi = dh.synchronization_function(["psi"], stencil="D3Q19")
        self.periodic = [LBMPeriodicityHandling(st, dh, n, streaming_pattern="push") for n in ("fA", "fB")]

    def arr(self, name):
        return self.dh.cpu_arrays[name][1:-1, 1:-1, 1:-1]

    def set_densities(self, rho_a, rho_b):
        """Populations at rest: f_si = w_i rho_s (the equilibrium at u = 0)."""
        self.arr("fA")[...] = rho_a[..., None] * self.w
        self.arr("fB")[...] = rho_b[..., None] * self.w
        self.macroscopic()

    def macroscopic(self):
        """rho, psi (with halo), j, F and u of the stored (post-stream, pre-collision) state."""
        self.dh.run_kernel(self.k_density)
        self.sync_psi()
        self.dh.run_kernel(self.k_force)

    def step(self):
        self.macroscopic()
        for k, name, per in zip(self.k_collide, ("fA", "fB"), self.periodic):
            self.dh.run_kernel(k)
            self.dh.swap(name, name + "_tmp")
            per()

    def run(self, max_steps, tol=1e-10, check=100):
        """Step until max |delta rho_s| over `check` steps < tol or max_steps: (steps, converged, change)."""
        prev, steps = self.arr("rho").copy(), 0
        while steps < max_steps:
            for _ in range(min(check, max_steps - steps)):
                self.step()
            steps += min(check, max_steps - steps)
            self.macroscopic()
            change = float(np.abs(self.arr("rho") - prev).max())
            if not np.isfinite(change):
                raise FloatingPointError(f"non-finite density after {steps} steps")
            if change < tol:
                return steps, True, change
            prev = self.arr("rho").copy()
        return steps, False, change

    def pressure(self):
        psi = self.arr("psi")
        return CS2 * self.arr("rho").sum(-1) + CS2 / 2 * np.einsum("...s,st,...t->...", psi, self.G, psi)

    def totals(self):
        """Mass of each component and total momentum (sum f c + F/2) of the current state."""
        rho, j, F = self.arr("rho"), self.arr("j"), self.arr("F")
        mom = (j + 0.5 * (F[..., :3] + F[..., 3:])).sum(axis=(0, 1, 2))
        return rho.sum(axis=(0, 1, 2)).tolist(), mom.tolist()


def _median_time(fn, steps, repeat):
    """Median over `repeat` blocks of the time per call of fn (median: the machine is shared)."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(steps):
            fn()
        times.append((time.perf_counter() - t0) / steps)
    return statistics.median(times)


def _setup(shape, inside, G, tau_a, tau_b, psi, threads, rho_major, rho_minor):
    t0 = time.perf_counter()
    sc = ShanChen(shape, G, tau_a, tau_b, psi, threads)
    sc.set_densities(np.where(inside, rho_major, rho_minor), np.where(inside, rho_minor, rho_major))
    return sc, {"G": G, "tau_a": tau_a, "tau_b": tau_b, "psi": psi, "shape": list(shape),
                "compile_s": round(time.perf_counter() - t0, 1)}


def _run_report(sc, out, steps, tol, probe=None, every=1000):
    """Run to equilibrium in blocks of `every` steps; add steps, convergence, wall time, mass drift,
    total momentum and, if given, probe() after each block (its last 3 values and their Aitken
    extrapolation, an estimate of the fully converged value when the approach is geometric)."""
    mass0, _ = sc.totals()
    t0, done, hist, converged, change = time.perf_counter(), 0, [], False, None
    while done < steps and not converged:
        n, converged, change = sc.run(min(every, steps - done), tol)
        done += n
        if probe:
            hist.append(float(probe()))
    mass, mom = sc.totals()
    out.update(steps=done, converged=converged, max_drho_per_100=change,
               wall_s=round(time.perf_counter() - t0, 2), total_momentum=mom,
               mass_rel_drift=[abs(m - m0) / m0 for m, m0 in zip(mass, mass0)])
    if probe:
        out["probe_last3"], out["probe_aitken"] = hist[-3:], hist[-1] if converged else None
        if len(hist) >= 3 and not converged:
            d1, d2 = hist[-1] - hist[-2], hist[-2] - hist[-3]
            out["probe_aitken"] = hist[-1] - d1 * d1 / (d1 - d2) if abs(d1) < abs(d2) else None


def flat_interface(G, tau_a=1.0, tau_b=1.0, psi="exp", n=None, rho_major=1.0, rho_minor=0.05,
                   steps=100000, tol=1e-10, threads=1):
    """4 x 4 x n box, A-rich slab in the middle half: bulk densities and sigma_mech."""
    n = n or 64
    z = np.arange(n)
    slab = np.broadcast_to((z >= n // 4) & (z < 3 * n // 4), (4, 4, n))
    sc, out = _setup((4, 4, n), slab, G, tau_a, tau_b, psi, threads, rho_major, rho_minor)
    _run_report(sc, out, steps, tol)
    rho, ps_, g = sc.arr("rho")[0, 0], sc.arr("psi")[0, 0], sc.G       # (n, 2) profiles along z
    nb = np.roll(ps_, -1, 0) + np.roll(ps_, 1, 0)
    pair = lambda v: sum(g[s, t] * ps_[:, s] * v[:, t] for s in range(2) for t in range(2))
    p_n = CS2 * rho.sum(1) + pair(nb) / 12                                # P_zz of the lattice tensor
    ca, cb = n // 2, 0                                                    # A-rich, B-rich centres
    a, b = rho[ca]
    # Continuum coexistence of the symmetric pair: Phi(a) - Phi(b) = G (psi(a) - psi(b)).
    mismatch = None
    if np.ndim(G) == 0 and abs(a - b) > 1e-3:
        dphi = np.log(np.expm1(a) / np.expm1(b)) if psi == "exp" else np.log(a / b)
        dpsi = G * (np.exp(-b) - np.exp(-a) if psi == "exp" else a - b)
        mismatch = (dphi - dpsi) / dpsi
    out.update(model="flat", rho_A_in_A_rich=a, rho_B_in_A_rich=b, rho_A_in_B_rich=rho[cb, 0],
               rho_B_in_B_rich=rho[cb, 1], sigma_mech=pair(nb - 2 * ps_).sum() / 18 / 2,
               p_normal_rel_spread=np.ptp(p_n) / p_n.mean(), pressure_bulk=sc.pressure()[0, 0, ca],
               coexistence_rel_mismatch=mismatch)
    return out


def droplet(G, R, tau_a=1.0, tau_b=1.0, psi="exp", n=None, rho_major=1.0, rho_minor=0.05,
            steps=6000, tol=1e-10, threads=1):
    """A droplet of radius R in a periodic n^3 box: Delta p, equimolar radius, spurious u."""
    n = n or max(48, 2 * round(2 * R))
    x = np.arange(n) - (n - 1) / 2
    r = np.sqrt(x[:, None, None] ** 2 + x[None, :, None] ** 2 + x[None, None, :] ** 2)
    sc, out = _setup((n, n, n), r < R, G, tau_a, tau_b, psi, threads, rho_major, rho_minor)
    c = n // 2
    _run_report(sc, out, steps, tol, probe=lambda: sc.pressure()[c, c, c] - sc.pressure()[0, 0, 0])
    rho, p = sc.arr("rho"), sc.pressure()
    a_in, a_out = rho[c, c, c, 0], rho[0, 0, 0, 0]                        # centre, far corner
    excess = (rho[..., 0] - a_out).sum() / (a_in - a_out)                  # equimolar volume
    phi = (rho[..., 0] - rho[..., 1]) / rho.sum(-1)
    out.update(model="droplet", R_init=R, p_in=p[c, c, c], p_out=p[0, 0, 0],
               delta_p=p[c, c, c] - p[0, 0, 0], R_equimolar=(3 * excess / (4 * np.pi)) ** (1 / 3),
               R_phi=(3 * (phi > 0).sum() / (4 * np.pi)) ** (1 / 3), rho_A_in=a_in, rho_A_out=a_out,
               rho_B_in=rho[c, c, c, 1], rho_B_out=rho[0, 0, 0, 1],
               u_spurious_max=np.sqrt((sc.arr("u") ** 2).sum(-1)).max())
    return out


def laplace(G, radii=(8, 12, 16, 20), steps=6000, coexist=True, **kw):
    """Droplets at several radii; fit Delta p = 2 sigma / R_equimolar through 0, with an intercept
    and with a 2 b / R^2 term. coexist: start from the flat-interface bulk densities (a droplet
    whose surroundings must dissolve more A than it holds disappears, e.g. psi='exp' near G = 4)."""
    flat = None
    if coexist:
        flat = flat_interface(G, **{k: kw[k] for k in ("tau_a", "tau_b", "psi", "threads") if k in kw})
        kw.update(rho_major=flat["rho_A_in_A_rich"], rho_minor=flat["rho_B_in_A_rich"])
    runs = [droplet(G, R, steps=steps, **kw) for R in radii]
    x = np.array([2 / d["R_equimolar"] for d in runs])

    def fit(dp):
        sigma0 = float(x @ dp / (x @ x))
        slope, icpt = np.polyfit(x, dp, 1)
        b, sig_t = np.polyfit(x / 2, dp / x, 1)      # Delta p R/2 = sigma + b/R (Tolman-like)
        rel_rms = lambda f: float(np.sqrt(np.mean((dp - f) ** 2)) / np.mean(np.abs(dp)))
        return {"sigma_through_origin": sigma0, "residual_through_origin": rel_rms(sigma0 * x),
                "sigma_with_intercept": float(slope), "intercept": float(icpt),
                "residual_with_intercept": rel_rms(slope * x + icpt), "sigma_1_over_R2": float(sig_t),
                "b_1_over_R2": float(b), "residual_1_over_R2": rel_rms(x * (sig_t + b * x / 2))}
    out = {"model": "laplace", "G": G, **fit(np.array([d["delta_p"] for d in runs]))}
    if all(d.get("probe_aitken") for d in runs):   # same fit to the extrapolated Delta p
        out["extrapolated"] = fit(np.array([d["probe_aitken"] for d in runs]))
    return {**out, "sigma_mech_flat": flat and flat["sigma_mech"],
            "init_densities": [kw.get("rho_major", 1.0), kw.get("rho_minor", 0.05)],
            "wall_s": round(sum(d["wall_s"] + d["compile_s"] for d in runs), 1), "runs": runs}


def kernel_mlups(n=64, steps=50, repeat=3, threads=1, G=3.6, reference=True):
    """MLUPS of the full two-component step (one update = one node, both components, one step)."""
    z = np.arange(n)
    sc, _ = _setup((n, n, n), np.broadcast_to(z < n // 2, (n, n, n)), G, 1.0, 1.0, "exp", threads, 1.0, 0.05)
    for _ in range(3):                               # warm-up: page in arrays, start OpenMP
        sc.step()
    out = {"model": "bench", "n": n, "threads": threads, "steps": steps,
           "mlups_two_component": round(n ** 3 / _median_time(sc.step, steps, repeat) / 1e6, 2)}
    run = sc.dh.run_kernel
    parts = {"density": lambda: run(sc.k_density), "psi_halo": sc.sync_psi, "force": lambda: run(sc.k_force),
             "collide_stream_A": lambda: run(sc.k_collide[0]), "pdf_halo_A": sc.periodic[0]}
    for name, fn in parts.items():                   # what one step spends where (ms)
        out[f"ms_{name}"] = round(_median_time(fn, steps, repeat) * 1e3, 3)
    if reference:                                    # single-component SRT, same n and threads
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        from lbmpy_peer import lbm_mlups
        out["mlups_single_component_srt"] = round(lbm_mlups(n, steps, repeat, threads)[0], 2)
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    sub = p.add_subparsers(dest="cmd", required=True)
    for name in ("flat", "droplet", "laplace", "bench"):
        q = sub.add_parser(name)
        opts = [("--threads", int, 1), ("--steps", int, None),
                ("--n", int, 64 if name in ("bench", "flat") else None)]
        if name == "bench":
            opts.append(("--repeat", int, 3))
        else:
            opts += [("--G", float, 3.6), ("--tau-a", float, 1.0), ("--tau-b", float, 1.0),
                     ("--rho-major", float, 1.0), ("--rho-minor", float, 0.05)]
            q.add_argument("--psi", choices=("exp", "linear"), default="exp")
        opts += {"droplet": [("--R", float, 12.0)],
                 "laplace": [("--radii", float, [8, 12, 16, 20])]}.get(name, [])
        for flag, typ, default in opts:
            q.add_argument(flag, type=typ, default=default, nargs="+" if flag == "--radii" else None)
        if name == "laplace":
            q.add_argument("--no-coexist", action="store_true", help="start from --rho-major/-minor")
    a = p.parse_args()
    if a.cmd == "bench":
        print(json.dumps(kernel_mlups(a.n, a.steps or 50, a.repeat, a.threads)))
        return
    kw = dict(tau_a=a.tau_a, tau_b=a.tau_b, psi=a.psi, rho_major=a.rho_major, rho_minor=a.rho_minor,
              threads=a.threads, n=a.n, **({"steps": a.steps} if a.steps else {}))
    if a.cmd == "flat":
        res = flat_interface(a.G, **kw)
    elif a.cmd == "droplet":
        res = droplet(a.G, a.R, **kw)
    else:
        res = laplace(a.G, radii=a.radii, coexist=not a.no_coexist, **kw)
    print(json.dumps(res))


if __name__ == "__main__":
    main()
