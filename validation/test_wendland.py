"""validation/wendland.py, the kernel transform and the liquid's friction share that rti.py,
cpb.py and self_induced.py predict from, against the kernel's moments (independent
quadratures of w(q) = (1 - q/2)^4 (1 + 2q) in real space)."""
import math

import numpy as np
import pytest

import wendland

Q = np.linspace(0.0, 2.0, 200001)
W_Q = (1.0 - Q / 2.0) ** 4 * (1.0 + 2.0 * Q)


def moment(n):
    """<r^n>/h^n of the 3D kernel."""
    return float(np.trapezoid(W_Q * Q ** (n + 2), Q) / np.trapezoid(W_Q * Q * Q, Q))


def test_variance_is_the_kernels_second_moment():
    """sigma_c^2/h^2 = <z^2> = <r^2>/3 = 4/15 (trapezoid on 2e5 intervals: 1e-10)."""
    assert wendland.VARIANCE == pytest.approx(moment(2) / 3.0, rel=1e-9)


@pytest.mark.parametrize("kh", [0.3, 1.2566370614359172, 3.0, 10.0])
def test_transform_and_slope_against_a_real_space_quadrature(kh):
    """W(kh) = <sin(kh q)/(kh q)> and dW/d(kh) = <q d/dx (sin x/x)> by the trapezoid on 2e5
    intervals (its error 1e-11 here; the module's Gauss-Legendre is at round-off)."""
    x = kh * Q
    sinc = np.sinc(x / math.pi)
    dsinc = np.zeros_like(x)
    dsinc[1:] = (x[1:] * np.cos(x[1:]) - np.sin(x[1:])) / x[1:] ** 2
    norm = np.trapezoid(W_Q * Q * Q, Q)
    assert float(wendland.transform(kh)) == pytest.approx(np.trapezoid(W_Q * Q * Q * sinc, Q) / norm, abs=1e-10)
    assert float(wendland.transform_slope(kh)) == pytest.approx(np.trapezoid(W_Q * Q ** 3 * dsinc, Q) / norm, abs=1e-10)
    assert wendland.transform(np.array([kh, kh])) == pytest.approx([wendland.transform(kh)] * 2, rel=1e-13)  # a vector of k is the same sum


def test_friction_shares_and_the_residual_coupling_viscosity():
    """local 1, mean W^2, residual 1 - W'^2/sigma_c^2; and at small k h_c what the residual
    form leaves of the coupling's viscosity, (share - W^2)/(kh)^4 = 1 - W^2 - W'^2/sigma_c^2
    over (kh)^4, is (<z^4> - sigma_c^4)/4 (docs/theory.md, "The residual reaction"), <z^4> =
    <r^4>/5 for an isotropic kernel. At kh = 0.02 the series' next term is (kh)^2 ~ 4e-4 of
    it; 1e-3 relative."""
    kh = 1.2566370614359172  # in.pack_wave's k h_c: the residual brake 0.714 lambda (docs/theory.md)
    assert wendland.liquid_friction_share("local", kh) == 1.0
    assert wendland.liquid_friction_share("mean", kh) == pytest.approx(float(wendland.transform(kh)) ** 2, rel=1e-15)
    assert wendland.liquid_friction_share("residual", kh) == pytest.approx(0.714, abs=5e-4)
    small = 0.02
    left = (wendland.liquid_friction_share("residual", small) - float(wendland.transform(small)) ** 2) / small ** 4
    assert left == pytest.approx((moment(4) / 5.0 - wendland.VARIANCE ** 2) / 4.0, rel=1e-3)
    with pytest.raises(ValueError, match="local, mean or residual"):
        wendland.liquid_friction_share("average", kh)
