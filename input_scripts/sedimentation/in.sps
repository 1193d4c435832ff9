# Single-particle sedimentation (SPS) in SPH water: Robinson, Ramaioli & Luding,
# IJMF 59 (2014) 121, section 3.2. A 100 um glass-like grain (2500 kg/m3) falls from
# rest in a 4 x 4 mm column of water, 6 mm deep, periodic in x and y, no-slip bottom.
# The fluid starts in hydrostatic equilibrium and settles (damped) with the grain held;
# then the grain is released and its velocity is written to ${out}.
#
# Script variables (-var NAME VALUE):
#   hd        h/d, fluid smoothing length over grain diameter   (default 2)
#   coupling  one-way | two-way                                 (default two-way)
#   drag      stokes | difelice                                 (default stokes)
#   csound    numerical sound speed in m/s                      (default 3)
#   tsettle   damped settling time before release, s            (default 0.01)
#   nrelax    release time in units of t_d                      (default 10)
#   hcfactor  coupling width h_c over h                         (default 1)
#   rcheck    yes | no: stop if h < 2 d (resolution_check)       (default yes)
#   substeps  fluid steps of N DEM steps (fix sphdem/fluid)     (default 1): the fluid's
#             step stays 0.3 h/c, the timestep is that over N
#   out       velocity file                                     (default sps_velocity.dat)
#   hydro     dump of fluid z, pressure, density at release     (default sps_hydrostatic.dump)

variable hd       index 2
variable coupling index two-way
variable drag     index stokes
variable csound   index 3
variable tsettle  index 0.01
variable nrelax   index 10
variable hcfactor index 1
variable rcheck   index yes
variable substeps index 1
variable out      index sps_velocity.dat
variable hydro    index sps_hydrostatic.dump

# --- physical parameters (SI) ---
variable d        equal 1.0e-4          # grain diameter
variable rhop     equal 2500.0          # grain density
variable rhof     index 1000.0          # the fluid: water by default (-var rhof, -var mu)
variable mu       index 8.9e-4
variable g        equal 9.81
variable L        equal 0.004           # column width (periodic)
variable H        equal 0.006           # water depth
variable top      equal 0.008           # box top
variable td       equal ${rhop}*${d}^2/(18*${mu})    # drag relaxation time

# --- resolution: h = 1.5 dx, h/d = hd ---
variable nx       equal round(1.5*${L}/(${hd}*${d}))
variable dx       equal ${L}/${nx}
variable h        equal 1.5*${dx}
variable zwall    equal -3*${dx}        # three layers of fixed boundary particles (support 2h = 3 dx)
variable mfluid   equal ${rhof}*${dx}^3
variable dt       equal 0.3*${h}/${csound}/${substeps}
variable nsettle  equal round(${tsettle}/${dt})
variable nrun     equal round(${nrelax}*${td}/${dt})
# the record at fluid steps (multiples of substeps), where a grain's velocity is its mean
# over the fluid step: in between it carries the sawtooth of gravity against the drag's impulse
variable nout     equal ${substeps}*(round(0.05*${td}/(${dt}*${substeps}))+1)

atom_style   granular
atom_modify  map array
communicate  single vel yes
boundary     p p f
newton       off
units        si

region       box block 0 ${L} 0 ${L} ${zwall} ${top} units box
create_box   3 box                       # 1 grain, 2 fluid, 3 boundary particles

lattice      sc ${dx} origin 0.5 0.5 0.5
region       water block INF INF INF INF 0 ${H} units box
region       floor block INF INF INF INF ${zwall} 0 units box
create_atoms 2 region water
create_atoms 3 region floor
variable     zg equal 0.8*${H}
variable     xg equal 0.5*${L}+0.25*${dx}      # off the lattice planes
create_atoms 1 single ${xg} ${xg} ${zg} units box

group        grain type 1
group        fluid type 2
group        floor type 3
group        sph type 2 3

set          group sph diameter ${dx}
set          group sph mass ${mfluid}
set          group grain diameter ${d}
set          group grain density ${rhop}

# --- grains: LIGGGHTS contact model (only the floor matters here) ---
fix          m1 all property/global youngsModulus peratomtype 1e7 1e7 1e7
fix          m2 all property/global poissonsRatio peratomtype 0.3 0.3 0.3
fix          m3 all property/global coefficientRestitution peratomtypepair 3 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5
fix          m4 all property/global coefficientFriction peratomtypepair 3 0.3 0.3 0.3 0.3 0.3 0.3 0.3 0.3 0.3

pair_style   hybrid gran model hertz tangential history sphdem viscosity laminar
pair_coeff   1 1 gran
pair_coeff   2*3 2*3 sphdem
pair_coeff   1 2*3 none
neighbor     $(0.2*v_h) bin
neigh_modify delay 0

fix          floorwall grain wall/gran model hertz tangential history primitive type 1 zplane 0.0

# --- fluid ---
fix          fl sph sphdem/fluid rho0 ${rhof} mu ${mu} soundspeed ${csound} &
             init hydrostatic ${H} ${g} boundary floor substeps ${substeps}
fix          cpl grain sphdem/couple fl coupling ${coupling} drag ${drag} hc $(v_hcfactor*v_h) resolution_check ${rcheck}
fix          grav all gravity ${g} vector 0 0 -1

timestep     ${dt}
thermo_style custom step time atoms f_fl[1] f_fl[2] f_fl[3] f_cpl[3] f_cpl[4]
thermo_modify norm no lost error
thermo       $(round(v_nsettle/5)+1)

# --- settle the fluid with the grain held (no integrator on it), damped ---
variable     gamma equal ${mfluid}/(0.1*${tsettle})
fix          move fluid nve
fix          damp fluid viscous ${gamma}
run          ${nsettle}
unfix        damp
run          $(round(v_nsettle/10))

# --- release: record the settled pressure field, then let the grain fall ---
dump         hyd fluid custom 100000000 ${hydro} id z f_fl[2] f_fl[1]
dump_modify  hyd first yes
run          0
undump       hyd
variable     t0 equal time
variable     t0s equal ${t0}
variable     tr equal time-${t0s}
variable     vz equal vz[$(count(all))]
variable     uf equal f_cpl[4]
fix          fall grain nve/sphere
fix          rec all print ${nout} "${tr} ${vz} ${uf}" file ${out} screen no title "# t_since_release vz_grain max_fluid_speed_at_grain"
thermo       $(round(v_nrun/10)+1)
run          ${nrun}
