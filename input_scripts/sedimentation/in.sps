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
#   rhof, mu  the fluid's density (kg/m3) and viscosity (Pa s)  (default water: 1000, 8.9e-4)
#   width     column width L (periodic in x and y), m           (default 0.004)
#   depth     liquid depth H, m (the periodic column's height)  (default 0.006)
#   zperiodic no: the walled column (no-slip floor, free surface); yes: a column periodic in
#             z too, of height H (rounded to the spacing), with no floor, no free surface
#             and no hydrostatic pressure       (default no). The weight that the floor would
#             carry, the grain's and the fluid's, is the mean pressure gradient rho_m g,
#             rho_m = (m_p + M_f)/(V_p + M_f/rho_f), applied as the forces it exerts (as in
#             in.cpb): rho_m g V_p on the grain and rho_m g/rho_f per unit mass on the fluid,
#             which sum to zero with gravity (one-way: rho_m = rho_f, the fluid gets no
#             reaction and carries itself; the slip is then the plain exact solution's). Total momentum then stays zero, the fluid's
#             mean moves up at m_p v/M_f, and ${out} gets the slip, the grain's velocity
#             less the fluid's mean (4th column), whose exact solution has the reduced mass:
#             t_d m_red/m_p, 1/m_red = 1/m_p + 1/M_f (validation/sps.py). Against the walled
#             column: no floor below the grain and no free surface above it, but an image of
#             the grain every H in z, and no limit on the time run (the grain wraps around)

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
variable width    index 0.004
variable depth    index 0.006
variable zperiodic index no
variable L        equal ${width}        # column width (periodic)
variable H        equal ${depth}        # water depth
variable top      equal ${H}+0.002      # box top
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
newton       off
units        si
jump         SELF box_${zperiodic}       # box_no (walled) or box_yes (periodic in z)
label        box_no
boundary     p p f
region       box block 0 ${L} 0 ${L} ${zwall} ${top} units box
create_box   3 box                       # 1 grain, 2 fluid, 3 boundary particles
lattice      sc ${dx} origin 0.5 0.5 0.5
region       water block INF INF INF INF 0 ${H} units box
region       floor block INF INF INF INF ${zwall} 0 units box
create_atoms 2 region water
create_atoms 3 region floor
jump         SELF boxmade
label        box_yes
# the periodic column: liquid only, a whole number of spacings high
variable     Hp equal round(${H}/${dx})*${dx}
variable     H delete
variable     H equal ${Hp}
boundary     p p p
region       box block 0 ${L} 0 ${L} 0 ${H} units box
create_box   3 box                       # type 3 (boundary particles) stays empty
lattice      sc ${dx} origin 0.5 0.5 0.5
create_atoms 2 box
label        boxmade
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

# --- fluid ---
jump         SELF fluid_${zperiodic}
label        fluid_no
fix          floorwall grain wall/gran model hertz tangential history primitive type 1 zplane 0.0
fix          fl sph sphdem/fluid rho0 ${rhof} mu ${mu} soundspeed ${csound} &
             init hydrostatic ${H} ${g} boundary floor substeps ${substeps}
jump         SELF fluidmade
label        fluid_yes
# held, the fluid's weight is carried by the lift alone; from the release on, rho_m g/rho_f
fix          fl sph sphdem/fluid rho0 ${rhof} mu ${mu} soundspeed ${csound} init uniform substeps ${substeps}
variable     glift equal ${g}
variable     lift atom mass*v_glift
fix          lift fluid addforce 0 0 v_lift
label        fluidmade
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
jump         SELF release_${zperiodic}
label        release_no
fix          fall grain nve/sphere
fix          rec all print ${nout} "${tr} ${vz} ${uf}" file ${out} screen no title "# t_since_release vz_grain max_fluid_speed_at_grain"
jump         SELF released
label        release_yes
# the mean pressure gradient rho_m g (see the header), from the masses as they are now
# (one-way coupling hands the fluid no reaction, so there it carries its own weight only)
variable     Vp equal PI*${d}^3/6
variable     Mf equal mass(fluid)
jump         SELF carry_${coupling}
label        carry_two-way
variable     rhom equal (${rhop}*${Vp}+${Mf})/(${Vp}+${Mf}/${rhof})
jump         SELF carried
label        carry_one-way
variable     rhom equal ${rhof}
label        carried
print        "SPS periodic: fluid mass ${Mf} kg, grain ${rhop}*${Vp} kg, mean density rho_m = ${rhom}"
variable     glift delete
variable     glift equal ${rhom}/${rhof}*${g}
fix          buoy grain addforce 0 0 $(v_rhom*v_Vp*v_g)
variable     pz atom mass*vz
compute      pfluid fluid reduce sum v_pz
variable     Uf equal c_pfluid/${Mf}
variable     slip equal v_vz-v_Uf
fix          fall grain nve/sphere
fix          rec all print ${nout} "${tr} ${slip} ${uf} ${Uf}" file ${out} screen no title "# t_since_release vz_grain-U_fluid max_fluid_speed_at_grain U_fluid (mean)"
label        released
thermo       $(round(v_nrun/10)+1)
run          ${nrun}
