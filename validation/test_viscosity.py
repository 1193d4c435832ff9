"""SPH laminar viscosity (Morris et al. 1997, pair_style sphdem's default) against exact solutions
(issue 19, section 7). The tolerances and the measurements they come from are in viscosity.py
beside the constants; `validation/run.py sph-shear-wave --full` and `sph-poiseuille --full` run
the longer resolution sweeps."""
import pytest

import viscosity


def test_lattice_symbol_of_the_morris_operator():
    """The closed-form decay rate of sin(kz) on the lattice (h = 1.5 dx, Wendland): without
    the regularisation it tends to nu k^2 (the lattice sum of the kernel's second moment is
    1.0006), with eta^2 = 0.01 h^2 to 0.9906 nu k^2, and it falls below as k h grows."""
    assert abs(viscosity.morris_symbol(10 ** 4, eta2=0.0) - 1) < 1e-3
    assert abs(viscosity.morris_symbol(10 ** 4) - 0.9906) < 1e-4
    s = [viscosity.morris_symbol(nz) for nz in (16, 24, 32, 48)]
    assert s == sorted(s) and s[-1] < 0.9906


def test_shear_wave_decays_at_nu_k2():
    """u_x = U sin(kz) in a periodic box (no pressure acts) decays at nu k^2 within
    WAVE_TOLERANCE (2.5%) at 24 and 32 particles per wavelength. Measured -1.80% and -1.39%
    (k h = 0.39, 0.29; 48: -1.11%, 64: -1.02%, converging to -0.94%, the Morris regularisation
    at fixed h/dx), each within 1e-4 of the lattice symbol with the kick's + nu k^2 dt/2; the
    error shrinks with resolution."""
    res = viscosity.shear_wave_case()
    assert res["passed"], res
    errors = [r["error"] for r in res["runs"]]
    assert all(e < 0 for e in errors) and errors == sorted(errors), errors
    assert res["error_vs_lattice_symbol"] < viscosity.WAVE_PREDICTION_TOLERANCE, res


def test_poiseuille_profile_between_boundary_particle_walls():
    """Body-force-driven flow between two walls of three layers of boundary particles, 10 and
    20 layers across, after 10 of the slowest mode's decay times: the steady profile is a
    parabola of curvature -g/(2 nu) within 1.5% (measured +0.57%, +0.85%; the bulk's limit
    +0.95%, the regularisation), the layer velocities lie on the exact parabola between the
    fitted no-slip planes within 2% of u_c (measured 0.61%, 0.86%; 40 layers: 0.92%, toward the
    regularisation's 0.95%), and the no-slip planes lie 0.50-0.65 spacings beyond the nominal
    walls (measured 0.592, 0.584 dx; 40 layers: 0.581 dx), i.e. 0.08 dx beyond the first layer
    of boundary particles. Against the nominal width the centreline is fast by
    (1 + 2 delta/W)^2 - 1: measured +24.8% and +12.7%."""
    res = viscosity.poiseuille_case()
    assert res["passed"], res
    for r in res["runs"]:
        assert r["layer_spread"] < 1e-9 * viscosity.POIS_UC  # the layers slide as rigid sheets
        width = 1 + 2 * r["wall_offset_dx"] / r["nz"]
        assert abs((1 + r["centre_error_nominal"]) / width ** 2 - 1) < 0.01, r


@pytest.mark.validation
def test_full_sweeps():
    assert viscosity.shear_wave_case(full=True)["passed"]
    assert viscosity.poiseuille_case(full=True)["passed"]
