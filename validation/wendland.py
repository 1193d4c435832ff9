"""The Wendland C2 kernel (support 2h) in Fourier space, and the liquid's own share of the
coupling's friction for each reaction form of fix sphdem/couple (docs/theory.md, "The
coupling's viscosity" and "The residual reaction"). One place for what rti.py (the
suspension's shear wave), cpb.py (the held pack's wave) and self_induced.py (a grain's own
reaction read back) predict from.

W(k h) is the kernel's 3D Fourier transform normalised to 1 at k = 0, a function of k h alone:
    W(kh) = int_0^2 w(q) q^2 sin(kh q)/(kh q) dq / int_0^2 w(q) q^2 dq,
    w(q) = (1 - q/2)^4 (1 + 2 q).
The integrand is the polynomial w q^2 times an entire function, so Gauss-Legendre quadrature
converges exponentially: 64 nodes give round-off (1e-15) for k h up to ~30, past any kernel
the scenes resolve. The slope dW/d(kh) is the same integral of the derivative of the sinc,
so it needs no finite differences."""
import numpy as np

# <z^2>/h^2 per direction of the 3D kernel: <r^2>/3 = (int w q^4 / int w q^2)/3 = 0.8/3
VARIANCE = 4.0 / 15.0

_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(64)
_Q = 1.0 + _NODES  # [-1, 1] -> [0, 2]
_MOMENT = _WEIGHTS * (1.0 - _Q / 2.0) ** 4 * (1.0 + 2.0 * _Q) * _Q * _Q
_MOMENT = _MOMENT / _MOMENT.sum()


def transform(kh):
    """W(k h), 1 at k = 0; kh a number or an array."""
    x = np.multiply.outer(np.asarray(kh, dtype=float), _Q)
    return np.sinc(x / np.pi) @ _MOMENT  # np.sinc(t) = sin(pi t)/(pi t)


def transform_slope(kh):
    """dW/d(kh): the kernel's moment of q d/dx (sin x/x) = q (x cos x - sin x)/x^2 at x = kh q,
    taken as -q x/3 (1 - x^2/10) where x is small (the series' next term is x^5/840)."""
    x = np.multiply.outer(np.asarray(kh, dtype=float), _Q)
    small = np.abs(x) < 1e-3
    safe = np.where(small, 1.0, x)
    slope = np.where(small, -x / 3.0 * (1.0 - x * x / 10.0), (safe * np.cos(safe) - np.sin(safe)) / (safe * safe))
    return (slope * _Q) @ _MOMENT


def liquid_friction_share(reaction, kh):
    """The liquid's own coefficient in the coupling's friction on a wave exp(i k z) (its row
    -Gamma (share u - W v); docs/theory.md, "The residual reaction"), at k h_c = kh:
    `local` 1 (each liquid atom is braked by its own slip), `mean` W^2 (the grain's mean slip
    spread back through the kernel), `residual` 1 - W'^2/sigma_c^2 (the friction on the
    residual about the linear fit in each grain's kernel, the fit's slope spread back; W' =
    dW/dk and sigma_c^2 = VARIANCE h_c^2, so in k h_c units W'(kh)^2/VARIANCE)."""
    if reaction == "local":
        return 1.0
    if reaction == "mean":
        return float(transform(kh)) ** 2
    if reaction == "residual":
        return 1.0 - float(transform_slope(kh)) ** 2 / VARIANCE
    raise ValueError(f"reaction must be local, mean or residual (got {reaction!r})")
