"""Rayleigh-Taylor instability of a particle-laden layer (Robinson, Ramaioli & Luding 2014;
the scene's parameters in docs/theory.md, "Reference cases"): growth rate of one wave on the interface between a suspension of
porosity eps above clear water, against Chandrasekhar's viscous two-layer dispersion
relation (Hydrodynamic and Hydromagnetic Stability, 1961, ch. X, sec. 94).

The suspension is a fluid of density rho_2 = eps rho_f + (1 - eps) rho_p and, in the
authors' comparison, a Krieger-type viscosity mu_2 = mu (1 - phi/0.63)^(-2.5 * 0.63),
phi = 1 - eps. For a wave exp(i k x + n t) between two semi-infinite fluids (1 below,
2 above), with alpha_j = rho_j/(rho_1 + rho_2), nu_j = mu_j/rho_j, q_j = sqrt(k^2 + n/nu_j),
the growth rate n > 0 is the root of

  -(g k (alpha_1 - alpha_2) + n^2)(alpha_1 q_2 + alpha_2 q_1 - k) - 4 k alpha_1 alpha_2 n^2
  + 4 k^2 n (alpha_1 nu_1 - alpha_2 nu_2)(alpha_2 q_1 - alpha_1 q_2 + k (alpha_1 - alpha_2))
  + 4 k^3 (alpha_1 nu_1 - alpha_2 nu_2)^2 (q_1 - k)(q_2 - k) = 0

(Chandrasekhar's relation multiplied by n^2; no surface tension). Its limits: n^2 = g k A
without viscosity (A the Atwood number), n = g (rho_2 - rho_1) / (2 k (mu_1 + mu_2)) when
viscosity dominates (validation/test_rti.py checks both).

rti   in.rti in the record's configuration (RECORD: `seed solenoidal`, `reaction residual`,
      `continuity mixture`): the measured growth rate of the wave's
      displacement amplitude A(t) (a straight-line fit of ln|A| after the seed's transient)
      against the mixture's linear initial-value problem of the same column, seed and window
      (as rti-linear); Krieger's two-layer relation, the authors' comparison, is reported
      beside it. The fluid's pressure gradient is the difference form (pair_style sphdem
      pressure difference); with the sum form the wave does not grow. run() is in.rti with its
      own defaults (the divergent seed, the local reaction, the liquid's continuity: the
      earlier records) against Krieger's relation.
rti-linear in.rti (by default `seed solenoidal`, `reaction mean`, `continuity mixture`) against
      the mixture's linear initial-value problem of the same column, seed and fit window
      (linear_column, linear_amplitudes, seed_velocity), in any liquid (--rhof, --mu).
rti-fluid  in.rti_fluid: the same column without grains, its upper half made heavier by a
      body force (0.315 rho g, the layer's weight contrast): the SPH water's own growth
      rate against the equal-inertia relation, fitted from two inviscid growth times on.
"""
import math

import numpy as np

import sps
import wendland
from common import SCRIPTS, fit_growth, run_liggghts, thermo_rows

D, RHO_P, RHO_F, MU, G = sps.D, sps.RHO_P, sps.RHO_F, sps.MU, sps.G
# Tolerance from the numbers: in.rti as it stands (the default local reaction, the start in
# equilibrium, `suspended yes`, the grains' contacts resolved, E = 1e4) measures n = 39.25 /s
# against 39.32 (Krieger), -0.19%; with the stiff contact it had before (E = 1e7, one step per
# contact: the top layer's touches from 44 ms on kicked the grains) +1.4%, 39.86 /s (318 s on a
# shared core). The fit window moves the rate by +-0.75% (39.1-39.7 /s over windows from 22 ms
# to 50-60 ms, with or without `tension no`, measured with the published reaction, fix
# sphdem/couple `reaction mean`, 39.5 /s over the default window; the start without
# equilibrium, `suspended no`, gives 39.0). 2.5% holds the measured +1.4% with that spread and
# a margin of 0.35 points, and still tells Krieger's viscosity from water's (40.4 /s, +2.7%).
# (A diffuse interface of the coupling's width, k h_c ~ 0.3, could lower n by up to 15% (Duff,
# Harlow & Hirt 1962); the measurement shows no such loss.)
TOLERANCE = 0.025
PHI_MAX = 0.63  # random close packing in the Krieger law


def krieger_viscosity(eps, mu=MU):
    """Effective viscosity of a suspension of solid fraction 1 - eps (Krieger-Dougherty)."""
    return mu * (1.0 - (1.0 - eps) / PHI_MAX) ** (-2.5 * PHI_MAX)


def mixture_density(eps, rho_f=RHO_F, rho_p=RHO_P):
    return eps * rho_f + (1.0 - eps) * rho_p


def _dispersion(n, k, buoyancy, a1, a2, nu1, nu2):
    # buoyancy = g k (rho1 - rho2)/(rho1 + rho2): the weight jump at the interface over the
    # two layers' inertia; a1, a2 the inertia shares
    q1, q2 = math.sqrt(k * k + n / nu1), math.sqrt(k * k + n / nu2)
    dnu = a1 * nu1 - a2 * nu2
    return (-(buoyancy + n * n) * (a1 * q2 + a2 * q1 - k) - 4 * k * a1 * a2 * n * n
            + 4 * k * k * n * dnu * (a2 * q1 - a1 * q2 + k * (a1 - a2))
            + 4 * k ** 3 * dnu * dnu * (q1 - k) * (q2 - k))


def growth_rate(k, rho1, rho2, mu1, mu2, g=G):
    """Growth rate n of the wave k, heavy fluid 2 above light fluid 1 (bisection in log n
    below the inviscid rate, which bounds it)."""
    if rho2 <= rho1:
        raise ValueError("stable: the upper fluid is not heavier")
    a1, a2 = rho1 / (rho1 + rho2), rho2 / (rho1 + rho2)
    return _root(k, g * k * (a1 - a2), a1, a2, mu1 / rho1, mu2 / rho2)


def body_force_growth_rate(k, extra, mu=MU, rho=RHO_F, g=G):
    """Growth rate of the wave k on one fluid whose upper half weighs (1 + extra) rho g
    (in.rti_fluid): the same relation with equal inertia, a1 = a2 = 1/2, and the weight
    jump -extra rho g, so n^2 = g k extra / 2 without viscosity."""
    if extra <= 0:
        raise ValueError("stable: the upper half is not heavier")
    return _root(k, -g * k * extra / 2, 0.5, 0.5, mu / rho, mu / rho)


def _root(k, buoyancy, a1, a2, nu1, nu2):
    """The root n in (0, sqrt(-buoyancy)) of the relation (bisection in log n)."""
    hi = math.sqrt(-buoyancy)
    lo = hi * 1e-12
    sign_lo = _dispersion(lo, k, buoyancy, a1, a2, nu1, nu2) > 0
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        if (_dispersion(mid, k, buoyancy, a1, a2, nu1, nu2) > 0) == sign_lo:
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)


def _column_basis(z, z0, k, q):
    """w, Dw, D^2 w, D^3 w (rows) of the four solutions e^(+-k (z - z0)), e^(+-q (z - z0))."""
    out = np.zeros((4, 4))
    for c, a in enumerate((k, -k, q, -q)):
        e = math.exp(a * (z - z0))
        out[:, c] = [e, a * e, a * a * e, a ** 3 * e]
    return out


def column_matrix(n, k, bounds, rho, mu, g=G):
    """The linear problem of a stack of viscous layers (layer j between bounds[j] and
    bounds[j + 1], density rho[j], viscosity mu[j]) on a no-slip floor under a free surface,
    for a mode w(z) cos(kx) e^(nt): in each layer (D^2 - k^2)(D^2 - q^2) w = 0,
    q^2 = k^2 + n rho/mu; at the floor w = Dw = 0; across an interface w, Dw, the shear stress
    mu (D^2 + k^2) w continuous and the normal stress -p + 2 mu Dw, with
    p = (mu (D^2 - k^2) - rho n) Dw/k^2, jumping by the displaced weight (rho_above -
    rho_below) g w/n; at the free surface no shear stress and -p + 2 mu Dw + rho g w/n = 0.
    Its determinant vanishes at the column's growth rates."""
    layers = len(rho)
    m = np.zeros((4 * layers, 4 * layers))
    qs = [math.sqrt(k * k + n * r / v) for r, v in zip(rho, mu)]
    mids = [0.5 * (bounds[j] + bounds[j + 1]) for j in range(layers)]

    def rows(j, z):
        w, dw, d2w, d3w = _column_basis(z, mids[j], k, qs[j])
        shear = mu[j] * (d2w + k * k * w)
        pressure = (mu[j] * (d3w - k * k * dw) - rho[j] * n * dw) / (k * k)
        return w, dw, shear, -pressure + 2 * mu[j] * dw

    w, dw, _, _ = rows(0, bounds[0])
    m[0, 0:4], m[1, 0:4] = w, dw
    r = 2
    for i in range(1, layers):
        below, above = rows(i - 1, bounds[i]), rows(i, bounds[i])
        for c in range(3):
            m[r, 4 * (i - 1):4 * i], m[r, 4 * i:4 * i + 4] = below[c], -above[c]
            r += 1
        m[r, 4 * i:4 * i + 4] = above[3]
        m[r, 4 * (i - 1):4 * i] = -below[3] + (rho[i] - rho[i - 1]) * g * below[0] / n
        r += 1
    w, _, shear, normal = rows(layers - 1, bounds[layers])
    m[r, 4 * (layers - 1):] = shear
    m[r + 1, 4 * (layers - 1):] = normal + rho[layers - 1] * g * w / n
    return m


def column_growth_rate(k, bounds, rho, mu, g=G):
    """The fastest growth rate of the wave k in the layered column (column_matrix): the
    largest sign change of its determinant below the inviscid two-layer rate of the largest
    density jump, refined by bisection in log n."""
    jump = max(abs(b - a) / (a + b) for a, b in zip(rho[:-1], rho[1:]))
    n_max = 1.01 * math.sqrt(g * k * jump)

    def det(n):
        sign, logdet = np.linalg.slogdet(column_matrix(n, k, bounds, rho, mu, g))
        return sign * math.exp(logdet - 60.0)
    ns = np.geomspace(1e-3 * n_max, n_max, 400)
    ds = [det(n) for n in ns]
    root = None
    for a, b, da, db in zip(ns[:-1], ns[1:], ds[:-1], ds[1:]):
        if da != 0.0 and db != 0.0 and (da > 0) != (db > 0):
            lo, hi = a, b
            for _ in range(80):
                mid = math.sqrt(lo * hi)
                if (det(mid) > 0) == (da > 0):
                    lo = mid
                else:
                    hi = mid
            root = math.sqrt(lo * hi)
    if root is None:
        raise ValueError("no growing mode below the inviscid rate")
    return root


def rti_column_growth_rate(eps, k, zi, zt, top, rho_f=RHO_F, mu=MU):
    """in.rti's column as the model's mixture sees it: clear liquid on the floor up to the
    interface zi, the suspension (the mixture's density, the liquid's viscosity: the model
    has no particle stress) up to zt, clear liquid again up to the free surface `top`."""
    rho_m = mixture_density(eps, rho_f)
    return column_growth_rate(k, [0.0, zi, zt, top], [rho_f, rho_m, rho_f], [mu, mu, mu])


def linear_column(rho_f=RHO_F, mu=MU, eps=0.793587545182106, width=4e-3, top=35 * 4e-3 / 30, rows=(15, 30),
                  smooth=0.0, nodes=280, spacing=None):
    """The linear initial-value problem of in.rti's column for the wave k = 2 pi/width, as the
    mixture: density rho0(z) (the liquid, the suspension's rows [rows) of the grain lattice,
    spacing s = `spacing` (default width/29, the full column's), each s thick, the liquid
    again; `column_geometry` gives another column's), the liquid's viscosity throughout; with
    smooth = h_c the layer's edges smoothed by the coupling kernel (the 3D Wendland kernel
    projected on z), as the model's porosity is. For w(z) cos(kx) and the displacement eta:
        d/dt [D(rho0 D w) - k^2 rho0 w] = mu (D^2 - k^2)^2 w - k^2 g rho0'(z) eta,  d eta/dt = w,
    on `nodes` intervals, no-slip floor (w = Dw = 0) and a free-slip lid at `top` (w = D^2 w = 0;
    the free surface 0.6 mm above the layer, where the wave is 1.5% of the interface's).
    Returns (z, rho0, A) with A the linear operator of the state [eta, w] at the inner nodes."""
    k = 2.0 * math.pi / width
    s = width / 29.0 if spacing is None else spacing
    lo, hi = (rows[0] + 0.25) * s - s / 2, (rows[1] - 1 + 0.25) * s + s / 2
    z = np.linspace(0.0, top, nodes + 1)
    dz = z[1] - z[0]
    if smooth > 0.0:
        q = np.linspace(-2.0 * smooth, 2.0 * smooth, 201)
        rr = np.linspace(0.0, 2.0 * smooth, 400)
        profile = []
        for qq in q:
            r = np.sqrt(qq * qq + rr * rr) / smooth
            profile.append(np.trapezoid(2.0 * math.pi * rr * np.where(r < 2.0, (2.0 - r) ** 4 * (1.0 + 2.0 * r), 0.0), rr))
        profile = np.array(profile) / np.trapezoid(profile, q)
        inside = np.array([np.trapezoid(profile * ((zz - q >= lo) & (zz - q <= hi)), q) for zz in z])
    else:
        inside = ((z >= lo) & (z <= hi)).astype(float)
    rho0 = rho_f + (mixture_density(eps, rho_f) - rho_f) * inside
    n = nodes - 1
    eye = np.eye(n)
    d2 = (np.diag(-2.0 * np.ones(n)) + np.diag(np.ones(n - 1), 1) + np.diag(np.ones(n - 1), -1)) / dz ** 2
    d4 = np.zeros((n, n))  # ghosts: w(-dz) = w(dz) at the floor, w(top + dz) = -w(top - dz) at the lid
    for i in range(n):
        for offset, c in zip(range(-2, 3), (1.0, -4.0, 6.0, -4.0, 1.0)):
            j = i + 1 + offset
            if j in (0, nodes):
                continue
            if j == -1:
                j = 1
            elif j == nodes + 1:
                j, c = nodes - 1, -c
            d4[i, j - 1] += c
    d4 /= dz ** 4
    viscous = mu * (d4 - 2.0 * k * k * d2 + k ** 4 * eye)
    inertia = _inertia(rho0, dz, k)
    weight = -k * k * G * np.diag(np.gradient(rho0, dz)[1:nodes])
    inv = np.linalg.inv(inertia)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = eye
    a[n:, :n] = inv @ weight
    a[n:, n:] = inv @ viscous
    return z, rho0, a


SEEDS = ("divergent", "solenoidal")  # in.rti's `seed`: the sign S of its horizontal velocity +1, -1


def seed_velocity(z, rho0, seed="solenoidal", seed_depth=0.002, vamp=3e-4, width=4e-3):
    """The vertical velocity w at linear_column's inner nodes that in.rti's seed leaves.
    in.rti gives u_z = -V cos(kx) e^(-k |z - z_i|), u_x = S V sin(kx) e^(-k |z - z_i|)
    sign(z - z_i). `solenoidal` (S = -1) is divergence-free: w is its u_z. `divergent`
    (S = +1) is not (div u = 2 k V cos(kx) e^(-k|z - z_i|) sign(z - z_i)): the column's sound
    waves carry that part off within a few acoustic times and the pressure, a gradient, leaves
    the curl of rho0 u as it was, so what remains is the divergence-free field of the same
    curl: for w(z) cos(kx), u_x = -Dw sin(kx)/k, the curl's amplitude is -(D(rho0 Dw) -
    k^2 rho0 w)/k, hence D(rho0 Dw) - k^2 rho0 w = -S k D(rho0 V sign e) - k^2 rho0 u_z
    (e = e^(-k |z - z_i|)), solved with w = 0 at the floor and the lid (in a uniform fluid
    w = -V k |z - z_i| e^(-k |z - z_i|)). The grains follow the liquid through that
    adjustment only where their relaxation time is short against the acoustic times (water-
    glycerol, t_d = 0.16 ms; not water, 1.6 ms)."""
    if seed not in SEEDS:
        raise ValueError(f"seed must be one of {SEEDS} (got {seed!r})")
    k = 2.0 * math.pi / width
    inner = z[1:-1]
    w_seed = -vamp * np.exp(-k * np.abs(inner - seed_depth))
    if seed == "solenoidal":
        return w_seed
    dz = z[1] - z[0]
    z_half = 0.5 * (z[:-1] + z[1:])
    rho_half = 0.5 * (rho0[:-1] + rho0[1:])
    flux = rho_half * vamp * np.sign(z_half - seed_depth) * np.exp(-k * np.abs(z_half - seed_depth))
    rhs = -k * (flux[1:] - flux[:-1]) / dz - k * k * rho0[1:-1] * w_seed
    return np.linalg.solve(_inertia(rho0, dz, k), rhs)


def _inertia(rho0, dz, k):
    """D(rho0 D .) - k^2 rho0 at the inner nodes (w = 0 at both ends)."""
    half = 0.5 * (rho0[:-1] + rho0[1:])
    inertia = (np.diag(-(half[:-1] + half[1:])) + np.diag(half[1:-1], 1) + np.diag(half[1:-1], -1)) / dz ** 2
    return inertia - k * k * np.diag(rho0[1:-1])


def linear_amplitudes(z, a, seed_depth=0.002, vamp=3e-4, width=4e-3, tend=0.2, dt=2e-4, rows=(15, 30),
                      seed="solenoidal", rho0=None, spacing=None):
    """in.rti's seed (no displacement; the velocity seed_velocity leaves, which needs the
    column's rho0 for `divergent`) evolved by the linear column (Crank-Nicolson), and the
    layer's amplitudes as in.rti records them: the mean displacement of the grain rows (all;
    starting within a quarter wavelength of the interface, 1 mm in the full column; above;
    the top two). Returns t and a dict of those series."""
    n = len(z) - 2
    if seed != "solenoidal" and rho0 is None:
        raise ValueError("the divergent seed's adjustment needs the column's density rho0")
    w0 = seed_velocity(z, rho0, seed, seed_depth, vamp, width)
    state = np.concatenate([np.zeros(n), w0])
    eye = np.eye(2 * n)
    step = np.linalg.solve(eye - 0.5 * dt * a, eye + 0.5 * dt * a)
    row_z = (np.arange(*rows) + 0.25) * (width / 29.0 if spacing is None else spacing)
    zmid = seed_depth + 0.25 * width  # in.rti's zmid
    groups = {"A": row_z, "A_lower_half": row_z[row_z < zmid],
              "A_upper_half": row_z[row_z >= zmid], "A_top_two_rows": row_z[-2:]}
    steps = int(round(tend / dt))
    out = {g: np.zeros(steps + 1) for g in groups}
    for m in range(1, steps + 1):
        state = step @ state
        eta = np.concatenate([[0.0], state[:n], [0.0]])
        for g, zs in groups.items():
            out[g][m] = float(np.mean(np.interp(zs, z, eta)))
    return dt * np.arange(steps + 1), out


def layer_growth_rate(eps, k, krieger=True, rho_f=RHO_F, mu=MU):
    """The suspension layer's growth rate in a liquid (rho_f, mu): Krieger viscosity or the
    liquid's."""
    mu2 = krieger_viscosity(eps, mu) if krieger else mu
    return growth_rate(k, rho_f, mixture_density(eps, rho_f), mu, mu2)


def parse_header(stdout):
    line = next(l for l in stdout.splitlines() if l.startswith("RTI: porosity"))
    words = line.replace(",", " ").split()
    return float(words[2]), float(words[words.index("k") + 2])


def smoothing_length(stdout):
    """in.rti's h as its header prints it."""
    words = next(l for l in stdout.splitlines() if l.startswith("RTI: porosity")).replace(",", " ").replace(";", " ").split()
    return float(words[words.index("h") + 2])


def column_geometry(stdout):
    """in.rti's column as its header prints it, in linear_column's terms: the width (the
    wavelength), the grain lattice's spacing s and the rows [rows) it fills (grain centres at
    (j + 1/4) s, from the interface z_i to the layer's top), the free surface `top` and
    z_i (the seed's depth), and the layer's porosity."""
    lines = stdout.splitlines()
    words = next(l for l in lines if l.startswith("RTI: porosity")).replace(",", " ").replace(";", " ").split()
    eps, nz = float(words[2]), int(words[9])
    spacing, width = float(words[words.index("spacing") + 1]), float(words[words.index("column") + 1])
    where = next(l for l in lines if l.startswith("RTI: interface")).replace(",", " ").split()
    zi, top = float(where[2]), float(where[-1])
    first = math.ceil(zi / spacing - 0.25 - 1e-9)
    return {"width": width, "spacing": spacing, "rows": (first, first + nz), "top": top, "seed_depth": zi, "eps": eps}


def start(suspended, workdir=None, tend=0.01, **extra_vars):
    """The first `tend` of in.rti: the liquid's pressure at the floor at the start, the grains'
    buoyant weight per area, and the liquid's largest speed over the span (thermo rows)."""
    _, proc, _ = run_liggghts(SCRIPTS / "rti" / "in.rti", {"tend": tend, "suspended": suspended, **extra_vars},
                              workdir=workdir)
    names, rows = thermo_rows(proc.stdout)
    line = next(l for l in proc.stdout.splitlines() if l.startswith("RTI: buoyant weight of the grains"))
    return {"floor_pressure": rows[0][names.index("pbot")], "grain_weight": float(line.split()[-2]),
            "max_speed": max(r[names.index("fl[2]")] for r in rows)}


FIT_UNTIL = 0.06  # the fit's window ends here (k A ~ 0.03), whatever the span run


def run_health(data):
    """in.rti's record beside the wave (columns 4 and 5): the largest departure of a grain's
    vertical velocity from the grains' mean and the liquid's largest speed, over the run."""
    if data.shape[1] < 5:
        return {}
    return {"grain_speed_departure_max": float(np.max(data[:, 3])), "liquid_speed_max": float(np.max(data[:, 4]))}


def run(ranks=1, workdir=None, eps=0.8, hd=2.0, tend=0.06, fit=True, rhof=RHO_F, mu=MU, fit_until=FIT_UNTIL,
        seed="divergent", reaction="local", **extra_vars):
    """in.rti's growth rate in the liquid (rhof, mu) against the viscous relation, fitted up to
    fit_until; the record (t, A, W rows) as "_series". fit=False: the record only, for a span
    too short to fit."""
    if seed not in SEEDS:
        raise ValueError(f"in.rti: seed must be one of {SEEDS} (got {seed!r})")
    variables = {"eps": eps, "hd": hd, "tend": tend, "rhof": rhof, "mu": mu, "seed": seed, "reaction": reaction,
                 **extra_vars}
    wd, proc, wall = run_liggghts(SCRIPTS / "rti" / "in.rti", variables, ranks=ranks, workdir=workdir)
    eps_layer, k = parse_header(proc.stdout)
    geometry = column_geometry(proc.stdout)
    data = np.loadtxt(wd / "rti_amplitude.dat", comments="#")
    if not fit:
        return {"case": "rti", "wall_s": round(wall, 2), "ranks": ranks, **run_health(data), "_series": data}
    t, a = data[:, 0], data[:, 1]
    n_krieger = layer_growth_rate(eps_layer, k, rho_f=rhof, mu=mu)
    n_water = layer_growth_rate(eps_layer, k, krieger=False, rho_f=rhof, mu=mu)
    # allow the seed one inviscid e-folding time to settle
    rho_m = mixture_density(eps_layer, rhof)
    n_inviscid = math.sqrt(G * k * (rho_m - rhof) / (rho_m + rhof))
    t_from = 1.0 / n_inviscid
    n = fit_growth(t, a, t_from, fit_until)
    err = n / n_krieger - 1
    health = run_health(data)
    return {"case": "rti", "passed": bool(abs(err) <= TOLERANCE), "error": abs(err), "tolerance": TOLERANCE,
            "wall_s": round(wall, 2), "ranks": ranks, "resolution": hd, "resolution_meaning": "h/d",
            "eps": eps_layer, "k": k, "growth_rate": n, "growth_rate_expected": n_krieger,
            "growth_rate_water_viscosity": n_water, "growth_rate_liquid_viscosity": n_water, "growth_rate_inviscid": n_inviscid, "signed_error": err,
            "rhof": rhof, "mu": mu, "seed": seed, "reaction": reaction,
            "continuity": str(extra_vars.get("continuity", "liquid")), "t_end": float(t[-1]), "fit_from": t_from,
            "fit_until": fit_until,
            "amplitude_finite": bool(np.all(np.isfinite(data))), **health, "h": smoothing_length(proc.stdout),
            "_series": data, "_geometry": geometry}


# Tolerance for rti-linear, the reference's own uncertainty: how the layer's edges enter the
# mixture. The model's porosity is the grains' kernel sum, smoothed over h_c; its grains carry
# their weight where they are. The linear problem with the kernel-smoothed edges against sharp
# ones, fitted over in.rti's window: 43.57 against 44.74 /s in water (+2.7%), 29.61 against
# 30.05 in water-glycerol (+1.5%); the grid (280 or 560 nodes) and the step (2e-4 or 1e-4 s)
# move it by 0.1% at most. 3%: the larger edge effect and a margin of 0.3 points.
LINEAR_TOLERANCE = 0.03


def linear_reference(geometry, rhof, mu, hc, seed, t_from, t_to, span=None):
    """The mixture's linear initial-value problem of in.rti's column (`geometry`, from
    column_geometry; linear_column with the layer's edges smoothed over h_c, the same seed)
    fitted over the model's window: the growth rate that in.rti's amplitude A should show
    there, the fastest mode's, and the problem's amplitudes (t, dict) over `span` (default
    the window) for comparisons."""
    g = geometry
    z, rho0, a = linear_column(rhof, mu, eps=g["eps"], width=g["width"], top=g["top"], rows=g["rows"], smooth=hc,
                               spacing=g["spacing"])
    t, amp = linear_amplitudes(z, a, seed_depth=g["seed_depth"], width=g["width"], tend=max(t_to, span or 0.0) + 1e-3,
                               rows=g["rows"], seed=seed, rho0=rho0, spacing=g["spacing"])
    return fit_growth(t, amp["A"], t_from, t_to), float(np.max(np.linalg.eigvals(a).real)), (t, amp)


def run_linear(ranks=1, workdir=None, seed="solenoidal", reaction="mean", continuity="mixture", rhof=RHO_F, mu=MU,
               tend=0.06, hd=2.0, case="rti-linear", **extra_vars):
    """rti-linear: in.rti's growth rate in the liquid (rhof, mu) against the mixture's linear
    initial-value problem of the same column (the width and the lattice as in.rti prints
    them), seed and fit window (linear_reference). The default is the seed that is the
    inviscid eigenmode, the published reaction (eq. 14) and the mixture's continuity (fix
    sphdem/fluid `continuity mixture`). With the liquid's continuity the early wave is the
    mixture's too (water 10 ms, water-glycerol 30 ms), but then the top of the layer grows
    faster (the climb); the local reaction's friction damps the wave (docs/validation.md, "RTI
    in water-glycerol: the seed and the reaction", "The climb"). The linear problem's
    amplitudes over the run's span as "_linear" (t, dict)."""
    for fixed in ("cut", "lid", "vamp"):
        if fixed in extra_vars:
            raise ValueError(f"rti-linear: the linear problem has in.rti's seed of 3e-4 m/s, an uncut interface and "
                             f"a free surface ({fixed} is not an option here)")
    res = run(ranks=ranks, workdir=workdir, tend=tend, rhof=rhof, mu=mu, hd=hd, seed=seed, reaction=reaction,
              continuity=continuity, fit_until=min(FIT_UNTIL, tend), **extra_vars)
    hc = res["h"] * float(extra_vars.get("hcfactor", 1.0))
    n_linear, n_mode, linear = linear_reference(res["_geometry"], rhof, mu, hc, seed, res["fit_from"],
                                                res["fit_until"], span=res["t_end"])
    err = res["growth_rate"] / n_linear - 1
    against_krieger = res["growth_rate"] / res["growth_rate_expected"] - 1
    res.update({"case": case, "passed": bool(res["amplitude_finite"] and abs(err) <= LINEAR_TOLERANCE),
                "error": abs(err), "signed_error": err, "tolerance": LINEAR_TOLERANCE,
                "growth_rate_expected": n_linear, "growth_rate_krieger": res["growth_rate_expected"],
                "growth_rate_linear_mode": n_mode, "error_against_krieger": against_krieger,
                "continuity": continuity, "_linear": linear})
    return res


# The record's configuration (docs/theory.md, "Rayleigh-Taylor reference", what `rti` is
# tested against): the seed that is the inviscid eigenmode (the divergent seed's acoustic
# adjustment leaves water's grains behind, so it has no mixture reference), the residual
# reaction (the local one adds the coupling's viscosity, 6.7 mu, a property of the kernel
# width that the continuum lacks; the published one, `mean`, has none but leaves the
# particle-scale motion within a kernel free, and the liquid of the layer's compacted top
# rows runs away from ~80 ms; the residual form brakes that motion and keeps 0.30 mu of the
# coupling's viscosity on this wave: docs/validation.md, "Sixth round") and the mixture's
# continuity (the liquid form's porosity rate drives the odd-even row mode at the layer's top
# face). Its reference is the mixture's linear problem of the same column, seed and window,
# with the liquid's viscosity (the model carries no particle stress).
RECORD = {"seed": "solenoidal", "reaction": "residual", "continuity": "mixture"}


def run_record(ranks=1, workdir=None, tend=0.06, **extra_vars):
    """rti: in.rti in the record's configuration (RECORD; an option given overrides it)
    against the mixture's linear problem (run_linear), within LINEAR_TOLERANCE; Krieger's
    relation as growth_rate_krieger."""
    return run_linear(ranks=ranks, workdir=workdir, tend=tend, case="rti", **{**RECORD, **extra_vars})


# Tolerance for rti-fluid: measured 44.6-44.9 /s from 40 or 50 ms to 80 ms against 43.5 /s
# (+2.5-3.1%); the weak compressibility, (n / (c k))^2 ~ 4e-4, and the amplitude, k A < 0.02,
# are far below that, so this is the discretisation at k h = 0.31 (the standing wave of
# in.wave, at the same resolution, is within 0.2%). 4%: the largest measured, +3.1%, with a
# margin of 0.9 points (above the fit window's 0.7-point spread).
FLUID_TOLERANCE = 0.04


def run_fluid(ranks=1, workdir=None, extra=0.315, tend=0.08, **extra_vars):
    variables = {"extra": extra, "tend": tend, **extra_vars}
    wd, proc, wall = run_liggghts(SCRIPTS / "rti" / "in.rti_fluid", variables, ranks=ranks, workdir=workdir)
    line = next(l for l in proc.stdout.splitlines() if l.startswith("RTI_FLUID: k"))
    k = float(line.replace(",", " ").split()[3])
    data = np.loadtxt(wd / "rti_fluid.dat", comments="#")
    t, a = data[:, 0], data[:, 2]
    expected = body_force_growth_rate(k, extra)
    n_inviscid = math.sqrt(G * k * extra / 2)
    n = fit_growth(t, a, 2.0 / n_inviscid)
    err = n / expected - 1
    return {"case": "rti-fluid", "passed": bool(np.all(np.isfinite(a)) and abs(err) <= FLUID_TOLERANCE),
            "error": abs(err), "tolerance": FLUID_TOLERANCE, "wall_s": round(wall, 2), "ranks": ranks,
            "k": k, "extra": extra, "growth_rate": n, "growth_rate_expected": expected,
            "growth_rate_inviscid": n_inviscid, "signed_error": err}


# The coupling's viscosity (in.shear_suspension, docs/theory.md "The coupling's viscosity").
# A shear wave that liquid and grains carry alike, in in.rti's suspension: liquid (per volume
# eps rho_f, velocity u) and grains ((1 - eps) rho_p, v) exchange momentum through the drag per
# volume Gamma = beta n_g (beta per grain, n_g grains per volume), each against the other's
# velocity averaged over the coupling kernel (the grain's Shepard average of the liquid, the
# local reaction's sum over the grains of a liquid atom's kernel). For u, v ~ sin(k z) with
# What the kernel's transform at k:
#     eps rho_f du/dt = -mu_l k^2 u - Gamma (u - What v),   (1 - eps) rho_p dv/dt = Gamma (What u - v),
# mu_l = mu times the Morris operator's lattice symbol (viscosity.morris_symbol). Its slow
# root is the decay; for What -> 1 it is (mu_l + Gamma (1 - What^2)/k^2) k^2 / rho_m, the
# mixture's own rate with the coupling's viscosity mu_c = Gamma (1 - What^2)/k^2 ~ Gamma
# sigma_c^2 added (sigma_c^2 = 0.267 h_c^2, Wendland C2's variance per direction).
# Tolerance: measured +0.44% (h_c = h) and +0.54% (h_c = 1.25 h) over 2-10 ms (the test's
# span; +0.4%, +0.5% over 2-20 ms); the prediction takes beta at Re -> 0, where the drag's
# 0.63 term at the wave's slip (Re ~ 4e-4) adds 0.26 sqrt(Re) = +0.5% to beta (+0.4% to the
# decay). 2% holds that and the fit with a margin, and is 20 times smaller than the
# coupling's share of the decay (88% at h_c = h).
SHEAR_TOLERANCE = 0.02
SHEAR_NZ, SHEAR_L, SHEAR_NXY, SHEAR_NGZ = 15, 2e-3, 8, 14  # in.shear_suspension's lattices


def coupled_shear_decay(hcfactor=1.0, rho_f=RHO_F, mu=MU, rho_p=RHO_P, d=D, reaction="local"):
    """in.shear_suspension's decay rate from the two-phase relation above, the mixture's own
    rate mu_l k^2/rho_m and the coupling's viscosity mu_c/mu. With reaction="residual" (fix
    sphdem/couple `reaction residual`) the liquid's friction acts on its residual about the
    linear fit in each grain's kernel; in the continuum, for a full kernel K of variance
    sigma_c^2 per direction, the fit of exp(i k z) about y is What e^(iky) + (-i What'/sigma_c^2)
    e^(iky) (z - y), and the kernel sum over the grains of the fit at the liquid is
    (What^2 + What'^2/sigma_c^2) u, so the liquid's row reads -Gamma ((1 - What'^2/sigma_c^2) u -
    What v) and mu_c = Gamma (1 - What^2 - What'^2/sigma_c^2)/k^2 ~ Gamma k^2 (<z^4> -
    sigma_c^4)/4, a factor of order (k h_c)^2 below the local form's. reaction="mean": the
    liquid's row -Gamma What (What u - v), no coupling viscosity."""
    import viscosity
    dx = SHEAR_L / SHEAR_NZ
    h, k = 1.5 * dx, 2.0 * math.pi / SHEAR_L
    s, sz = SHEAR_NXY * dx / SHEAR_NXY, SHEAR_L / SHEAR_NGZ
    n_g = 1.0 / (s * s * sz)
    eps = 1.0 - n_g * math.pi * d ** 3 / 6.0
    beta = 2.88 * math.pi * mu * d * eps ** -2.7  # Di Felice at Re -> 0: C_d u_s -> 4.8^2 mu/(rho_f d), chi -> 3.7
    gamma = beta * n_g
    hc = hcfactor * h
    w = float(wendland.transform(k * hc))
    mu_l = mu * viscosity.morris_symbol(SHEAR_NZ, L=SHEAR_L)
    rl, rg = eps * rho_f, (1.0 - eps) * rho_p
    own = wendland.liquid_friction_share(reaction, k * hc)  # the liquid's: 1, What^2 or 1 - What'^2/sigma_c^2
    a = np.array([[-(mu_l * k * k + gamma * own) / rl, gamma * w / rl], [gamma * w / rg, -gamma / rg]])
    decay = -float(np.max(np.linalg.eigvals(a).real))
    return {"decay": decay, "mixture_rate": mu_l * k * k / (rl + rg), "mu_c_over_mu": gamma * (own - w * w) / (k * k) / mu,
            "eps": eps, "kernel_transform": w}


def suspension_shear(ranks=1, workdir=None, hcfactor=1.0, tend=0.01, reaction="local"):
    """in.shear_suspension: the fitted decay of the liquid's and the grains' shear wave (from
    2 ms, past the start's adjustment) against coupled_shear_decay."""
    wd, proc, wall = run_liggghts(SCRIPTS / "rti" / "in.shear_suspension",
                                  {"hcfactor": hcfactor, "tend": tend, "reaction": reaction}, ranks=ranks, workdir=workdir)
    data = np.loadtxt(wd / "shear_suspension.dat", comments="#")
    t = data[:, 0]
    window = t >= 2e-3
    liquid = -float(np.polyfit(t[window], np.log(np.abs(data[window, 1])), 1)[0])
    grains = -float(np.polyfit(t[window], np.log(np.abs(data[window, 2])), 1)[0])
    ref = coupled_shear_decay(hcfactor, reaction=reaction)
    err = liquid / ref["decay"] - 1
    return {"case": "sph-suspension-shear", "passed": bool(abs(err) <= SHEAR_TOLERANCE and abs(grains / liquid - 1) < 0.01),
            "error": abs(err), "signed_error": err, "tolerance": SHEAR_TOLERANCE, "wall_s": round(wall, 2),
            "ranks": ranks, "hcfactor": hcfactor, "reaction": reaction, "decay_liquid": liquid, "decay_grains": grains,
            "decay_expected": ref["decay"], "decay_mixture_without_coupling_viscosity": ref["mixture_rate"],
            "mu_c_over_mu": ref["mu_c_over_mu"], "eps": ref["eps"], "_series": data}


def suspension_shear_case(ranks=1):
    runs = [suspension_shear(ranks, hcfactor=f) for f in (1.0, 1.25)]
    return {"case": "sph-suspension-shear", "passed": all(r["passed"] for r in runs),
            "error": max(r["error"] for r in runs), "tolerance": SHEAR_TOLERANCE, "ranks": ranks,
            "runs": [{k: v for k, v in r.items() if not k.startswith("_")} for r in runs]}


CASES = {"rti": run_record, "rti-fluid": run_fluid, "rti-linear": run_linear, "sph-suspension-shear": suspension_shear_case}
