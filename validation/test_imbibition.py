"""The pores' capillary suction (fix sphdem/couple `capillary`): imbibition of a held dry bed."""
import math

import numpy as np
import pytest

from common import SCRIPTS, run_liggghts
import imbibition


def short_run(tmp_path, name, ranks=1, **var):
    """in.imbibition at CI size (6 x 6 grains across, 8 layers, a 5 mm reservoir, 12 ms): h(t) from the slab's free face."""
    wd = tmp_path / name
    variables = dict(dict(tend=0.012, width=6, nbed=8, nres=10, mu=0.05), **var)
    _, proc, _ = run_liggghts(SCRIPTS / "imbibition" / "in.imbibition", variables, ranks=ranks, workdir=wd)
    t, mass, zlow = imbibition.read_record(wd / "imbibition.dat")
    assert np.all(np.isfinite(zlow)) and "nan" not in proc.stdout.lower()
    return t, (zlow - zlow[0]) / imbibition.EPS, mass


def test_capillary_draws_the_liquid_into_the_dry_bed_on_one_and_two_ranks(tmp_path):
    """Without capillarity the reservoir under a dry bed stays put (no gravity, nothing drives
    it: its free face moves less than 1 um in 12 ms, measured 0); with it the bed draws the slab
    up. The pull per area is at most p_c (the liquid fills at most the whole volume where p_c
    rises), so with no resistance at all the slab (mass rho z_b per area) would rise by
    p_c t^2 / (2 rho z_b), h <= that / eps (10 mm at 12 ms); Washburn's h = sqrt(K t) with the
    bed's full resistance (1.2 mm) is a lower bound, since the kernel's smoothing of the bed's
    edge lowers the resistance there (measured 1.81 mm). On 2 ranks the same h(t) to 1e-6 of h
    (the sums add in another order; measured 1.3e-15)."""
    t0, h0, m0 = short_run(tmp_path, "off", cap=0)
    t1, h1, m1 = short_run(tmp_path, "on")
    t2, h2, m2 = short_run(tmp_path, "on2", ranks=2)
    assert np.max(np.abs(h0)) < 1e-6
    assert np.max(m0) == 0.0  # no liquid above the bed's edge
    eps, pc = imbibition.EPS, imbibition.capillary_pressure()
    washburn = math.sqrt(imbibition.washburn_k(imbibition.permeability(1e-3, 0.05), 0.05) * t1[-1])
    inertial = pc / (imbibition.RHO * 10 * imbibition.DX) * t1[-1] ** 2 / 2 / eps  # the slab of nres = 10 layers
    print(f"h at {t1[-1]:.4f} s: {h1[-1] * 1e3:.3f} mm (Washburn {washburn * 1e3:.3f}, inertial bound "
          f"{inertial * 1e3:.3f}); 2 ranks: largest difference {np.max(np.abs(h2 - h1)) / h1[-1]:.2e} of h")
    assert washburn < h1[-1] < inertial
    assert len(t2) == len(t1)
    assert np.max(np.abs(h2 - h1)) < 1e-6 * h1[-1]


@pytest.mark.validation
def test_imbibition_follows_washburn():
    """sph-imbibition (18,667 steps, 33 min on this busy 2-core machine): Washburn's K from the
    front's speed within 20% of 2 k p_c / (mu eps) (the issue's tolerance; measured +4.0% over
    h = 8-12 mm), and the wetted bed saturated: liquid over pore volume above 0.8 in the layers
    behind the front (measured 0.995-1.21 at h = 13.3 mm)."""
    r = imbibition.case()
    print({k: v for k, v in r.items() if not k.startswith("_")})
    assert r["passed"], r
    behind = [s for z, s in r["saturation_layers"] if z < 0.8 * r["h_end"]]
    assert behind and min(behind) > 0.8, r["saturation_layers"]
