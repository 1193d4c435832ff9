"""A small SPH-DEM box script, with parts that the error tests replace one at a time."""

TEMPLATE = """
atom_style   granular
atom_modify  map array
{comm}
boundary     {boundary}
newton       off
units        si
region       box block 0 0.002 0 0.002 -0.0006 0.003 units box
create_box   3 box
lattice      sc 0.0002 origin 0.5 0.5 0.5
region       water block INF INF INF INF 0 0.002 units box
region       floor block INF INF INF INF -0.0006 0 units box
create_atoms 2 region water
create_atoms 3 region floor
create_atoms 1 single 0.00105 0.00105 0.0015 units box
group        grain type 1
group        fluid type 2
group        floor type 3
group        sph type 2 3
set          group sph diameter 0.0002
set          group sph mass 8e-9
set          group grain diameter {diameter}
set          group grain density 2500
fix          m1 all property/global youngsModulus peratomtype 1e7 1e7 1e7
fix          m2 all property/global poissonsRatio peratomtype 0.3 0.3 0.3
fix          m3 all property/global coefficientRestitution peratomtypepair 3 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5
fix          m4 all property/global coefficientFriction peratomtypepair 3 0.3 0.3 0.3 0.3 0.3 0.3 0.3 0.3 0.3
pair_style   hybrid gran model hertz tangential history {pair}
pair_coeff   1 1 gran
pair_coeff   2*3 2*3 sphdem
{cross}
neighbor     0.00005 bin
fix          fl {fluidgroup} {fluid}
fix          cpl grain sphdem/couple {couple}
fix          grav all gravity 9.81 vector 0 0 -1
fix          move fluid nve
fix          fall grain nve/sphere
{extra}
timestep     {dt}
thermo       10
run          {steps}
"""

DEFAULTS = dict(
    comm="communicate single vel yes",
    boundary="p p f",
    diameter="5e-5",
    pair="sphdem viscosity laminar",
    fluidgroup="sph",
    fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 init hydrostatic 0.002 9.81 boundary floor",
    couple="fl coupling two-way drag stokes",
    dt="1e-5",
    steps="20",
    cross="pair_coeff   1 2*3 none",  # keeps gran off grain-fluid pairs
    extra="",  # more commands before the run (fixes of the scene)
)


def script(**changes):
    values = dict(DEFAULTS)
    values.update(changes)
    return TEMPLATE.format(**values)
