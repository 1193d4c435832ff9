"""fix sphdem/couple's kernel (docs/styles/fix_sphdem_couple.md, `kernel`): the porosity it
gives the liquid around one grain is eq. 6 of Robinson et al. (2014) with the chosen kernel,
eps_a = 1 - V_j W(r_aj, h_c), and by default the kernel is pair sphdem's."""
import math

import numpy as np
import pytest

from common import run_liggghts

SCRIPT = """
atom_style   granular
atom_modify  map array
communicate  single vel yes
boundary     p p p
newton       off
units        si
region       box block 0 0.004 0 0.004 0 0.004 units box
create_box   2 box
lattice      sc 0.0005 origin 0.5 0.5 0.5
create_atoms 2 box
create_atoms 1 single {gx} {gy} {gz} units box
group        grain type 1
group        fluid type 2
set          group fluid diameter 0.0005
set          group fluid mass $(1000*0.0005^3)
set          group grain diameter {d}
set          group grain density 2500
fix          m1 all property/global youngsModulus peratomtype 1e7 1e7
fix          m2 all property/global poissonsRatio peratomtype 0.3 0.3
fix          m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.5 0.5 0.5
fix          m4 all property/global coefficientFriction peratomtypepair 2 0.3 0.3 0.3 0.3
pair_style   hybrid gran model hertz tangential history sphdem {pair}
pair_coeff   1 1 gran
pair_coeff   2 2 sphdem
pair_coeff   1 2 none
neighbor     0.0002 bin
fix          fl fluid sphdem/fluid rho0 1000 mu 1e-3 soundspeed 10 hmax 0.0012
fix          cpl grain sphdem/couple fl hc {hc} resolution_check no {couple}
dump         d fluid custom 1 d.txt id x y z f_fl[4]
dump_modify  d format "%d %.17g %.17g %.17g %.17g"
timestep     1e-7
run          0
"""
GRAIN = np.array([0.00213, 0.00196, 0.00207])  # off the lattice: every distance differs
D, HC, L = 0.0006, 0.0007, 0.004


def wendland(r, h):
    q = np.minimum(r / h, 2.0)
    return 21.0 / (256.0 * math.pi * h**3) * (2.0 - q) ** 4 * (1.0 + 2.0 * q)


def cubic_spline(r, h):
    q = r / h
    inner = 1.0 - 1.5 * q**2 + 0.75 * q**3
    outer = 0.25 * np.maximum(2.0 - q, 0.0) ** 3
    return np.where(q < 1.0, inner, outer) / (math.pi * h**3)


def porosity(tmp_path, name, pair, couple):
    work = tmp_path / name
    work.mkdir()
    path = work / "in.kernel"
    path.write_text(SCRIPT.format(gx=GRAIN[0], gy=GRAIN[1], gz=GRAIN[2], d=D, hc=HC, pair=pair, couple=couple))
    run_liggghts(path, workdir=work, timeout=120)
    data = np.loadtxt(work / "d.txt", skiprows=9)
    sep = data[:, 1:4] - GRAIN
    sep -= L * np.round(sep / L)  # periodic: the nearest image
    return np.linalg.norm(sep, axis=1), data[:, 4]


@pytest.mark.parametrize("pair, couple, kernel", [
    ("", "", wendland),                                          # both default
    ("kernel cubicspline", "", cubic_spline),                    # the coupling follows the pair
    ("kernel cubicspline", "kernel wendland", wendland),         # or its own keyword
    ("", "kernel cubicspline", cubic_spline),
])
def test_porosity_is_eq6_with_the_chosen_kernel(tmp_path, pair, couple, kernel):
    """Every liquid atom's 1 - eps equals V_j W(r, h_c) of the chosen kernel to round-off
    (relative 1e-9: the sums are one term, in double precision), and some 40 atoms lie in
    the grain's support; the other kernel would differ by 10-100% of 1 - eps."""
    r, eps = porosity(tmp_path, "run", pair, couple)
    volume = math.pi * D**3 / 6.0
    expected = volume * kernel(r, HC)
    near = r < 2.0 * HC
    assert near.sum() > 30
    assert np.allclose(1.0 - eps, expected, rtol=1e-9, atol=1e-15), np.abs(1.0 - eps - expected).max()
