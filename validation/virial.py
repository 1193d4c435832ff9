"""Mechanical (virial) pressure of the SPH liquid in a region, from dump snapshots of the
droplet and flat-layer scenes (input_scripts/surface_tension, ndump > 0): the EOS pressure is
not the liquid's stress where pair forces other than the pressure act. Per atom a,
    W_a = m_a |u_a - u_cm|^2 + (1/2) sum_b x_ab . F_ab,
F_ab the pair forces on a: the SPH pressure force of the sum form (Omega taken as 1, its bulk
value) and the cohesion of surface_tension.h. The region's pressure tensor is
sum_a W_a (x) / V with V = sum_a m_a/rho_a; its trace/3 is the mechanical pressure, and
for the flat layer the normal component zz is the one that mechanical equilibrium fixes."""
import math

import numpy as np

WENDLAND_NORM = 21.0 / (256.0 * math.pi)
COHESION_C = math.pi / 15680.0


def read_dump(path):
    """One snapshot of `dump custom ... id x y z vx vy vz mass f_fl[1] f_fl[2]`: (N, 10) array."""
    with open(path) as fh:
        lines = fh.readlines()
    k = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    return np.loadtxt(lines[k + 1:])


def _grad_factor(r, h):
    t = np.clip(2.0 - r / h, 0.0, None)
    return -10.0 * WENDLAND_NORM / h ** 5 * t ** 3


def _cohesion(r, dx, sigma, kappa):
    s = sigma * dx / (COHESION_C * kappa ** 5)
    q = r / (kappa * dx)
    return np.where(q < 1.0, s * (1 - q) ** 2 * (4.0 / 7.0 - q), 0.0)


def pressure_tensor(snap, select, sigma, rho0=1000.0, hfactor=1.5, kappa=3.0, periodic=None, per_atom=False):
    """Virial pressure tensors (kinetic + SPH pressure + cohesion, and the parts) of the atoms
    where select(x) is true. periodic: box lengths (Lx, Ly, None) for minimum images.
    per_atom: also the selected atoms' total tensors W_a (not divided by a volume)."""
    x, v, m, rho, p = snap[:, 1:4], snap[:, 4:7], snap[:, 7], snap[:, 8], snap[:, 9]
    h = hfactor * np.cbrt(m / rho)
    dxs = np.cbrt(m / rho0)
    idx = np.nonzero(select(x))[0]
    ucm = np.sum(m[:, None] * v, axis=0) / np.sum(m)
    parts = {"kinetic": np.zeros((3, 3)), "sph": np.zeros((3, 3)), "cohesion": np.zeros((3, 3))}
    rcut = max(2.0 * h.max(), kappa * dxs.max())
    each = []
    for a in idx:
        d = x[a] - x
        if periodic is not None:
            for c, L in enumerate(periodic):
                if L:
                    d[:, c] -= L * np.round(d[:, c] / L)
        r = np.sqrt(np.sum(d * d, axis=1))
        nb = (r < rcut) & (r > 0)
        d, r = d[nb], r[nb]
        b = np.nonzero(nb)[0]
        rhoab = rho[a] * rho[b]
        s = (p[a] * _grad_factor(r, h[a]) + p[b] * _grad_factor(r, h[b])) / rhoab
        fs = -(m[a] * m[b] * s)[:, None] * d                       # SPH pressure force on a
        fc = (_cohesion(r, 0.5 * (dxs[a] + dxs[b]), sigma, kappa) / r)[:, None] * d
        u = v[a] - ucm
        ws, wc, wk = 0.5 * d.T @ fs, 0.5 * d.T @ fc, m[a] * np.outer(u, u)
        parts["sph"] += ws
        parts["cohesion"] += wc
        parts["kinetic"] += wk
        if per_atom:
            each.append(ws + wc + wk)
    vol = float(np.sum(m[idx] / rho[idx]))
    out = {k: t / vol for k, t in parts.items()}
    out["total"] = sum(out.values())
    out["eos_mean"] = float(np.mean(p[idx]))
    out["atoms"] = int(len(idx))
    if per_atom:
        out["per_atom"], out["index"] = np.array(each), idx
    return out


def drop_tension(snap, sigma, **kw):
    """The mechanical tension of a resting drop's surface, from the atoms' virial tensors
    about its centre of mass: sum_a (W_NN - W_T)_a / (4 pi R^2) = int (P_N - P_T) r^2 dr / R^2
    (N, T: radial and tangential), with R from the volume sum m/rho; and the pressure jump that
    the same stresses carry, p_in - p_out = 2 int (P_N - P_T)/r dr = sum_a 2 (W_NN - W_T)_a/(4 pi r_a^3)
    (the radial balance dP_N/dr = 2 (P_T - P_N)/r), over r > R/2. Returns (sigma, R, jump)."""
    m, rho = snap[:, 7], snap[:, 8]
    c = np.sum(snap[:, 1:4] * m[:, None], axis=0) / np.sum(m)
    t = pressure_tensor(snap, lambda x: np.ones(len(x), bool), sigma, per_atom=True, **kw)
    n = snap[:, 1:4] - c
    n /= np.linalg.norm(n, axis=1)[:, None]
    wnn = np.einsum("ka,kab,kb->k", n, t["per_atom"], n)
    wt = 0.5 * (np.trace(t["per_atom"], axis1=1, axis2=2) - wnn)
    radius = (3 * np.sum(m / rho) / (4 * math.pi)) ** (1 / 3)
    r = np.linalg.norm(snap[:, 1:4] - c, axis=1)
    outer = r > 0.5 * radius  # inside, W_NN = W_T up to noise that 1/r^3 would blow up
    jump = float(np.sum(2 * (wnn - wt)[outer] / (4 * math.pi * r[outer] ** 3)))
    return float(np.sum(wnn - wt) / (4 * math.pi * radius ** 2)), radius, jump
