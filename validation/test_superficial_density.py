"""The superficial density where the liquid has no neighbours to spread against
(docs/theory.md, "Porosity following"): a lone liquid particle entering a porous block, and
boundary particles made inside a bed."""
import numpy as np

from common import run_liggghts

SCRIPT = """
atom_style   granular
atom_modify  map array
communicate  single vel yes
boundary     p p f
newton       off
units        si
region       box block 0 0.004 0 0.004 0 0.010 units box
create_box   3 box
# a fixed porous block: grains d = 0.4 mm on a 0.5 mm lattice (solid fraction 0.27), z 5-9 mm
lattice      sc 0.0005 origin 0.5 0.5 0.5
region       block block INF INF INF INF 0.005 0.009 units box
create_atoms 1 region block
# boundary particles made inside the block, and one liquid particle rising into it at 1 m/s
region       wallzone block INF INF INF INF 0.0076 0.0086 units box
lattice      sc 0.0004 origin 0.25 0.25 0.25
create_atoms 3 region wallzone
create_atoms 2 single 0.002 0.002 0.002 units box
group        grain type 1
group        fluid type 2
group        wall type 3
group        sph type 2 3
set          group sph diameter 0.0004
set          group sph mass $(1000*0.0004^3)
set          group grain diameter 0.0004
set          group grain density 2500
set          group fluid vz 1.0
fix          m1 all property/global youngsModulus peratomtype 1e7 1e7 1e7
fix          m2 all property/global poissonsRatio peratomtype 0.3 0.3 0.3
fix          m3 all property/global coefficientRestitution peratomtypepair 3 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5
fix          m4 all property/global coefficientFriction peratomtypepair 3 0.3 0.3 0.3 0.3 0.3 0.3 0.3 0.3 0.3
pair_style   hybrid gran model hertz tangential history sphdem viscosity laminar
pair_coeff   1 1 gran
pair_coeff   2*3 2*3 sphdem
pair_coeff   1 2*3 none
neighbor     0.0002 bin
neigh_modify exclude type 3 3
fix          fl sph sphdem/fluid rho0 1000 mu 1e-6 soundspeed 10 boundary wall hmax 0.0009
fix          cpl grain sphdem/couple fl coupling two-way drag stokes hc 0.0012
fix          move fluid nve
dump         d sph custom 2000 d.*.txt id type z f_fl[1] f_fl[4]
dump_modify  d format "%d %d %.17g %.17g %.17g"   # full precision: s is checked to 1e-9
timestep     2e-6
run          2000
"""


def test_lone_particle_and_walls_keep_the_liquid_density_in_pores(tmp_path):
    """After 2000 steps the particle is 1 mm inside the block (eps ~0.75) and 1.6 mm from
    the boundary particles: no neighbour within 2h (1.3 mm), so continuity leaves its
    density unchanged, and without following it would carry rho0 into the pores, s =
    rho/(eps rho0) = 1/eps = 1.34, a pressure of B (1.34^7 - 1) = 7.6 B, though it is a lone
    droplet. Its kernel is empty, so its volume follows the pores: s = 1 to round-off. The
    boundary particles are within the fluid's cutoff plus skin (2.0 mm): their porosity is
    computed, and, made at rho0 inside the block, they start at s = 1 too (before: 1/eps,
    a wall pushing at 9 B where the liquid arrives)."""
    path = tmp_path / "in.lone"
    path.write_text(SCRIPT)
    run_liggghts(path, workdir=tmp_path, timeout=300)
    d = np.loadtxt(tmp_path / "d.2000.txt", skiprows=9, ndmin=2)
    kind, z, rho, eps = d[:, 1], d[:, 2], d[:, 3], d[:, 4]
    s = rho / (1000.0 * eps)
    fluid, wet_walls = kind == 2, (kind == 3) & (eps < 0.9)
    # 1 m/s for 4 ms from 2 mm: 6 mm, less the drag (mu 1e-6) in the block, measured 2.1e-8 m
    assert abs(z[fluid][0] - 0.006) < 1e-6, z[fluid]
    assert eps[fluid][0] < 0.8, eps[fluid]      # inside the block
    # round-off: measured 8.9e-16 (fluid) and 0 (walls), read at full precision (dump_modify)
    assert abs(s[fluid][0] - 1.0) < 1e-12, s[fluid]
    assert wet_walls.sum() > 0
    assert np.all(np.abs(s[wet_walls] - 1.0) < 1e-12), s[wet_walls]
