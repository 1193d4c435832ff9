"""The self-induced slip of an isolated grain under two-way coupling, derived (docs/theory.md,
"Self-induced velocity ... the constants derived"): the reaction F(t) spread over the coupling
kernel W(h_c) moves an incompressible fluid at rest, and the grain reads the fluid back
through the same kernel. Per unit force the read-back velocity after an impulse is

    K(tau) = (1/rho_f) sum over k of W^(k)^2 (1 - (k.z/|k|)^2) exp(-nu k^2 tau)

(the unsteady Stokes response: the projection keeps the solenoidal part; W^ the kernel's
Fourier transform). The column is periodic in x and y (width L: the sum runs over
k_x, k_y = 2 pi (i, j)/L) and unbounded in z (an integral over k_z); the floor and the
free surface are left out. A vertical force uniform in x and y is pure pressure (k along z:
the projection is zero), so the mean flow takes no part. The grain's force on the fluid is
its drag, F(t) = 3 pi mu d u_t (1 - exp(-t/t_d)), and the grain follows the induced
velocity through its own relaxation t_d, so its velocity error is
u_self filtered by exp(-t/t_d)/t_d. No constant is fitted.

The grain moves through the fluid at its slip, and reads the fluid where it is, not where its
earlier reaction acted: K is taken at the offset X(t) - X(s) between the two places (a factor
cos(k_z delta) in the sum). That matters where the grain crosses its kernel faster than
viscosity spreads the reaction over it, u_t h_c/nu >> 1 (air at h_c = 6 d: 28; water: 6, with
a fall of 0.14 mm by 10 t_d): the grain outruns its own reaction. What stays behind is its
trail, the reaction along its path; in a column periodic in z (height: in.sps zperiodic) the
grain meets that trail again at every pass, so the column's height enters too.""" 
import math

import numpy as np

import wendland

G = 9.81


def response_table(hc, width, nu, taus, offsets, height=None, kmax_h=8.0, nkz=600):
    """rho_f K(tau, delta): the read-back velocity per unit impulse, a time tau after it acted,
    at a vertical offset delta from where it acted (the grain has moved on; delta = 0 is the
    K(tau) of the module's text). K(tau, delta) = sum_k W^2 (1 - (k_z/k)^2) exp(-nu k^2 tau)
    cos(k_z delta). height None: the column unbounded in z (an integral over k_z); otherwise
    periodic in z with that height (a sum over k_z = 2 pi m/height, the grain's images in z)."""
    kmax = kmax_h / hc
    n = int(kmax * width / (2.0 * math.pi)) + 1
    if height is None:
        kz = np.linspace(0.0, kmax, nkz)
        quad = np.full(nkz, kz[1] - kz[0])
        quad[0] *= 0.5
        quad[-1] *= 0.5
        quad *= 2.0 / (2.0 * math.pi)  # both signs of k_z, dk_z/(2 pi) per unit length
    else:
        m = np.arange(0, int(kmax * height / (2.0 * math.pi)) + 1)
        kz = 2.0 * math.pi * m / height
        quad = np.where(m == 0, 1.0, 2.0) / height  # +-m, 1/height per unit length
    table_k = np.linspace(0.0, 1.5 * kmax, 2000)
    table_w = wendland.transform(table_k * hc)
    taus = np.asarray(taus, dtype=float)
    by_kz = np.zeros((len(taus), len(kz)))
    for i in range(n + 1):
        for j in range(n + 1):
            kp2 = (2.0 * math.pi / width) ** 2 * (i * i + j * j)
            if kp2 == 0.0 or kp2 > kmax * kmax:
                continue
            images = (1 if i == 0 else 2) * (1 if j == 0 else 2)  # +-i, +-j
            k2 = kp2 + kz * kz
            w2 = np.interp(np.sqrt(k2), table_k, table_w) ** 2
            by_kz += images * (w2 * kp2 / k2 * quad)[None, :] * np.exp(-nu * np.outer(taus, k2))
    return by_kz @ np.cos(np.outer(kz, np.asarray(offsets, dtype=float))) / (width * width)


def impulse_response(hc, width, nu, taus, **kw):
    """K(tau) * rho_f at the place the impulse acted (offset 0)."""
    return response_table(hc, width, nu, taus, [0.0], **kw)[:, 0]


def _bilinear(xs, ys, table, x, y):
    i = np.clip(np.searchsorted(xs, x) - 1, 0, len(xs) - 2)
    j = np.clip(np.searchsorted(ys, y) - 1, 0, len(ys) - 2)
    a = np.clip((x - xs[i]) / (xs[i + 1] - xs[i]), 0.0, 1.0)
    b = np.clip((y - ys[j]) / (ys[j + 1] - ys[j]), 0.0, 1.0)
    return ((1 - a) * (1 - b) * table[i, j] + a * (1 - b) * table[i + 1, j]
            + (1 - a) * b * table[i, j + 1] + a * b * table[i + 1, j + 1])


def grain_error(d, hc, rho_f, mu, t_over_td, rho_p=2500.0, width=4e-3, height=None, moving=True):
    """The grain's relative velocity error (two-way over the exact Stokes fall) and the
    read-back velocity over the exact velocity, at the times t_over_td (in t_d). moving: the
    grain reads the fluid where it is, X(t) = u_t (t - t_d (1 - exp(-t/t_d))) below its
    start relative to the fluid, not where its earlier reaction acted (False: the fixed point
    of the earlier derivation). height: the column periodic in z (None: unbounded)."""
    nu = mu / rho_f
    t_d = rho_p * d * d / (18.0 * mu)
    u_t = (rho_p - rho_f) * G * d * d / (18.0 * mu)
    t_end = float(np.max(t_over_td)) * t_d
    taus = np.concatenate([[0.0], np.geomspace(1e-6 * t_end, t_end, 160)])
    fall = lambda t: u_t * (t - t_d * (1.0 - np.exp(-t / t_d)))
    offsets = np.concatenate([[0.0], np.geomspace(1e-3 * hc, max(fall(t_end), 2e-3 * hc), 300)]) if moving \
        else np.array([0.0, 1.0])
    table = response_table(hc, width, nu, taus, offsets, height=height)
    t = np.linspace(0.0, t_end, 300)
    u_self = np.zeros_like(t)  # over u_t
    for m in range(1, len(t)):
        s = np.linspace(0.0, t[m], 400)
        offset = np.minimum(fall(t[m]) - fall(s), offsets[-1]) if moving else np.zeros_like(s)
        u_self[m] = np.trapezoid((1.0 - np.exp(-s / t_d)) * _bilinear(taus, offsets, table, t[m] - s, offset), s)
    u_self *= 3.0 * math.pi * mu * d / rho_f
    lag = np.zeros_like(t)
    for m in range(1, len(t)):
        lag[m] = np.trapezoid(u_self[:m + 1] * np.exp(-(t[m] - t[:m + 1]) / t_d), t[:m + 1]) / t_d
    exact = 1.0 - np.exp(-t / t_d)
    want = np.asarray(t_over_td, dtype=float) * t_d
    safe = np.where(exact > 0, exact, 1.0)
    return np.interp(want, t, lag / safe), np.interp(want, t, u_self / safe)


if __name__ == "__main__":
    for name, rho_f, mu in (("water", 1000.0, 8.9e-4), ("water-glycerol", 1150.0, 8.9e-3), ("air", 1.18, 1.86e-5)):
        for hcd in (2, 3, 5, 6):
            e, _ = grain_error(1e-4, hcd * 1e-4, rho_f, mu, [10.0])
            fixed, _ = grain_error(1e-4, hcd * 1e-4, rho_f, mu, [10.0], moving=False)
            print(f"{name:15s} h_c = {hcd} d: grain {100 * e[0]:.2f}% fast at 10 t_d "
                  f"({100 * fixed[0]:.2f}% at a fixed point)")
