"""Bad input gives a clear LIGGGHTS error naming the style, the keyword and the value."""
import math
import re

import pytest

from common import SCRIPTS, error_line, error_of, run_liggghts
from small_box import DEFAULTS, script

DEFAULTS_FLUID = DEFAULTS["fluid"]

CASES = [
    # (what is wrong, template changes, expected words in the ERROR line)
    ("missing rho0", dict(fluid="sphdem/fluid mu 8.9e-4 soundspeed 3"),
     ["Fix sphdem/fluid (id fl)", "'rho0' is required"]),
    ("negative viscosity", dict(fluid="sphdem/fluid rho0 1000 mu -1 soundspeed 3"),
     ["Fix sphdem/fluid (id fl)", "'mu'", "-1"]),
    ("unknown keyword", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 colour blue"),
     ["Fix sphdem/fluid (id fl)", "unknown keyword 'colour'"]),
    ("non-numeric value", dict(fluid="sphdem/fluid rho0 water mu 8.9e-4 soundspeed 3"),
     ["Fix sphdem/fluid (id fl)", "'rho0'", "water"]),
    ("no sound speed", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4"),
     ["Fix sphdem/fluid (id fl)", "'soundspeed' or 'umax'"]),
    ("adapt above 1", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 adapt 1.5"),
     ["Fix sphdem/fluid (id fl)", "'adapt'", "1.5"]),
    ("tension neither yes nor no", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 tension maybe"),
     ["Fix sphdem/fluid (id fl)", "'tension'", "maybe"]),
    ("unfilled neither yes nor no", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 tension no unfilled some"),
     ["Fix sphdem/fluid (id fl)", "'unfilled'", "some"]),
    ("unfilled with tension", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 tension yes unfilled yes"),
     ["Fix sphdem/fluid (id fl)", "'unfilled yes' needs 'tension no'", "tension yes"]),
    ("unfilled kernel with tension",
     dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 tension yes unfilled kernel"),
     ["Fix sphdem/fluid (id fl)", "'unfilled kernel' needs 'tension no'", "tension yes"]),
    ("retention with tension", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 retention 0.072 45 1.1e-3"),
     ["Fix sphdem/fluid (id fl)", "'retention' needs 'tension no'", "tension yes"]),
    ("retention at a non-wetting angle",
     dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 tension no retention 0.072 120 1.1e-3"),
     ["Fix sphdem/fluid (id fl)", "'retention'", "[0, 90)", "120"]),
    ("retention with a value missing", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 tension no retention 0.072 45"),
     ["Fix sphdem/fluid (id fl)", "'retention'", "SIGMA ANGLE DIAMETER"]),
    ("retention with a negative diameter",
     dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 tension no retention 0.072 45 -1e-3"),
     ["Fix sphdem/fluid (id fl)", "'retention'", "-1e-3"]),
    ("shifting above one spacing", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 shifting 1.5"),
     ["Fix sphdem/fluid (id fl)", "'shifting'", "(0, 1]", "1.5"]),
    ("shifting zero", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 shifting 0"),
     ["Fix sphdem/fluid (id fl)", "'shifting'", "0"]),
    ("shifting neither no nor a distance", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 shifting yes"),
     ["Fix sphdem/fluid (id fl)", "'shifting'", "yes"]),
    ("lost neither warn nor error", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 lost stop"),
     ["Fix sphdem/fluid (id fl)", "'lost'", "warn or error", "stop"]),
    ("continuity neither liquid nor mixture", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 continuity grains"),
     ["Fix sphdem/fluid (id fl)", "'continuity'", "grains"]),
    ("fluid fix on the grains", dict(fluidgroup="all"),
     ["Fix sphdem/couple (id cpl)", "fluid fix fl is on group 'all'", "grains of group 'grain'"]),
    ("h below 2 d", dict(diameter="2e-4"),
     ["Fix sphdem/couple (id cpl)", "below 2 d", "0.0004"]),
    ("time step above the Courant limit", dict(dt="1e-3"),
     ["Fix sphdem/fluid (id fl)", "timestep 0.001", "Courant"]),
    ("unknown kernel", dict(pair="sphdem kernel gauss"),
     ["Pair sphdem", "unknown kernel 'gauss'"]),
    ("unknown pressure form", dict(pair="sphdem pressure density"),
     ["Pair sphdem", "unknown pressure form 'density'", "sum or difference"]),
    ("pressure diffusion above 1", dict(pair="sphdem pressure difference diffusion 2"),
     ["Pair sphdem", "'diffusion'", "[0, 1]", "2"]),
    ("negative pressure diffusion", dict(pair="sphdem pressure difference diffusion -0.01"),
     ["Pair sphdem", "'diffusion'", "-0.01"]),
    ("pressure diffusion with the sum form", dict(pair="sphdem diffusion 0.01"),
     ["Pair sphdem", "'diffusion' 0.01", "'pressure difference'"]),
    ("pressure diffusion nan", dict(pair="sphdem pressure difference diffusion nan"),
     ["Pair sphdem", "'diffusion'", "finite number", "'nan'"]),
    ("boundary particles given an integrator", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 boundary sph"),
     ["Fix sphdem/fluid (id fl)", "boundary group 'sph'", "integrator fix move"]),
    ("coupling to a fix that is not the fluid", dict(couple="grav coupling two-way"),
     ["Fix sphdem/couple (id cpl)", "'grav'", "not sphdem/fluid"]),
    ("unknown drag law", dict(couple="fl drag ergun"),
     ["Fix sphdem/couple (id cpl)", "'drag'", "ergun"]),
    ("unknown coupling kernel", dict(couple="fl kernel gaussian"),
     ["Fix sphdem/couple (id cpl)", "'kernel'", "wendland or cubicspline", "gaussian"]),
    ("substeps not a whole number", dict(fluid=DEFAULTS_FLUID + " substeps 1.5"),
     ["Fix sphdem/fluid (id fl)", "'substeps'", "1.5"]),
    # the fluid's step is timestep x substeps: 1e-5 x 10 is above 0.6 h/c = 6e-5
    ("fluid step of the substeps above the Courant limit", dict(fluid=DEFAULTS_FLUID + " substeps 10"),
     ["Fix sphdem/fluid (id fl)", "timestep 1e-05 x substeps 10 = 0.0001", "Courant", "timestep x substeps"]),
    ("suspended neither yes nor no", dict(fluid=DEFAULTS_FLUID + " suspended maybe"),
     ["Fix sphdem/fluid (id fl)", "'suspended'", "maybe"]),
    ("suspended without a hydrostatic start",
     dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 suspended yes boundary floor"),
     ["Fix sphdem/fluid (id fl)", "'suspended yes'", "init hydrostatic"]),
    # the grains' weight is spread over the box's cross-section: a laterally uniform column
    ("suspended in a box not periodic across", dict(fluid=DEFAULTS_FLUID + " suspended yes", boundary="f p f"),
     ["Fix sphdem/fluid (id fl)", "'suspended yes'", "periodic in x and y"]),
    ("unknown reaction form", dict(couple="fl reaction smooth"),
     ["Fix sphdem/couple (id cpl)", "'reaction'", "local, mean or residual", "smooth"]),
    # the residual reaction is a form of the liquid's side of the coupling, which one-way has not
    ("residual reaction with one-way coupling", dict(couple="fl coupling one-way reaction residual"),
     ["Fix sphdem/couple (id cpl)", "'reaction residual' needs 'coupling two-way'", "one-way"]),
    ("residual reaction before one-way coupling", dict(couple="fl reaction residual coupling one-way"),
     ["Fix sphdem/couple (id cpl)", "'reaction residual' needs 'coupling two-way'", "one-way"]),
    # the capillary suction of the pores (fix sphdem/couple capillary SIGMA ANGLE)
    ("negative surface tension", dict(couple="fl coupling two-way capillary -0.07 0"),
     ["Fix sphdem/couple (id cpl)", "'capillary'", "surface tension must be positive", "-0.07"]),
    ("zero surface tension", dict(couple="fl coupling two-way capillary 0 0"),
     ["Fix sphdem/couple (id cpl)", "'capillary'", "surface tension must be positive", "(got 0)"]),
    ("contact angle above 180", dict(couple="fl coupling two-way capillary 0.07 190"),
     ["Fix sphdem/couple (id cpl)", "'capillary'", "contact angle must lie in [0,180]", "190"]),
    ("negative contact angle", dict(couple="fl coupling two-way capillary 0.07 -5"),
     ["Fix sphdem/couple (id cpl)", "'capillary'", "contact angle must lie in [0,180]", "-5"]),
    ("capillary with one-way coupling", dict(couple="fl coupling one-way capillary 0.07 0"),
     ["Fix sphdem/couple (id cpl)", "'capillary' needs 'coupling two-way'", "one-way"]),
    ("capillary before one-way coupling", dict(couple="fl capillary 0.07 0 coupling one-way"),
     ["Fix sphdem/couple (id cpl)", "'capillary' needs 'coupling two-way'", "one-way"]),
    ("capillary without an angle", dict(couple="fl coupling two-way capillary 0.07"),
     ["Fix sphdem/couple (id cpl)", "'capillary' needs no, or the surface tension SIGMA"]),
    ("capillary surface tension not a number", dict(couple="fl capillary water 0"),
     ["Fix sphdem/couple (id cpl)", "'capillary'", "water"]),
    ("capillary surface tension nan", dict(couple="fl capillary nan 0"),
     ["Fix sphdem/couple (id cpl)", "'capillary'", "finite number", "'nan'"]),
    ("capillary angle inf", dict(couple="fl capillary 0.07 inf"),
     ["Fix sphdem/couple (id cpl)", "'capillary'", "finite number", "'inf'"]),
    # the grains' interface at the liquid's free surface (fix sphdem/couple interface yes) and
    # their contact angles by type (capillary SIGMA peratomtype: fix property/global contactAngle)
    ("interface without capillary", dict(couple="fl coupling two-way interface yes"),
     ["Fix sphdem/couple (id cpl)", "'interface yes' needs 'capillary SIGMA ANGLE'"]),
    ("interface with one-way coupling", dict(couple="fl coupling one-way capillary 0.07 120 interface yes"),
     ["Fix sphdem/couple (id cpl)", "'interface yes' needs 'coupling two-way'", "one-way"]),
    ("interface neither yes nor no", dict(couple="fl capillary 0.07 120 interface maybe"),
     ["Fix sphdem/couple (id cpl)", "'interface'", "yes or no", "maybe"]),
    ("interface without a value", dict(couple="fl capillary 0.07 120 interface"),
     ["Fix sphdem/couple (id cpl)", "'interface' needs yes or no"]),
    ("interface angle above 180", dict(couple="fl capillary 0.07 181 interface yes"),
     ["Fix sphdem/couple (id cpl)", "'capillary'", "contact angle must lie in [0,180]", "181"]),
    ("angles by type without the property", dict(couple="fl capillary 0.07 peratomtype interface yes"),
     ["Fix sphdem/couple (id cpl)", "'capillary 0.07 peratomtype'", "fix ID all property/global contactAngle peratomtype",
      "A3"]),
    ("angle by type above 180", dict(couple="fl capillary 0.07 peratomtype interface yes",
                                     extra="fix ca all property/global contactAngle peratomtype 200 90 90"),
     ["Fix sphdem/couple (id cpl)", "'capillary 0.07 peratomtype'", "atom type 1 the angle 200", "[0,180]"]),
    ("negative angle by type", dict(couple="fl capillary 0.07 peratomtype",
                                    extra="fix ca all property/global contactAngle peratomtype 60 -10 90"),
     ["Fix sphdem/couple (id cpl)", "'capillary 0.07 peratomtype'", "atom type 2 the angle -10", "[0,180]"]),
    ("angles for fewer types than the box has", dict(couple="fl capillary 0.07 peratomtype interface yes",
                                                     extra="fix ca all property/global contactAngle peratomtype 60 90"),
     ["Fix sphdem/couple (id cpl)", "'capillary 0.07 peratomtype'", "contactAngle holds 2 value(s)",
      "atom type 3 has no contact angle"]),
    # the drag of partly wetted grains (fix sphdem/couple relative_permeability no|irmay)
    ("unknown relative permeability", dict(couple="fl relative_permeability corey"),
     ["Fix sphdem/couple (id cpl)", "'relative_permeability'", "no or irmay", "corey"]),
    ("relative permeability without a form", dict(couple="fl relative_permeability"),
     ["Fix sphdem/couple (id cpl)", "'relative_permeability' needs no or irmay"]),
    # non-finite numbers: StyleArgs::number() refuses them for every keyword
    ("infinite coupling width", dict(couple="fl hc inf"),
     ["Fix sphdem/couple (id cpl)", "'hc'", "finite number", "'inf'"]),
    ("coupling width nan", dict(couple="fl hc nan"),
     ["Fix sphdem/couple (id cpl)", "'hc'", "finite number", "'nan'"]),
    ("infinite viscosity", dict(fluid="sphdem/fluid rho0 1000 mu inf soundspeed 3"),
     ["Fix sphdem/fluid (id fl)", "'mu'", "finite number", "'inf'"]),
    ("infinite reference density", dict(fluid="sphdem/fluid rho0 inf mu 8.9e-4 soundspeed 3"),
     ["Fix sphdem/fluid (id fl)", "'rho0'", "finite number", "'inf'"]),
    ("overflowing reference density", dict(fluid="sphdem/fluid rho0 1e999 mu 8.9e-4 soundspeed 3"),
     ["Fix sphdem/fluid (id fl)", "'rho0'", "finite number", "'1e999'"]),
    ("sound speed nan", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed nan"),
     ["Fix sphdem/fluid (id fl)", "'soundspeed'", "finite number", "'nan'"]),
    ("gamma nan", dict(fluid=DEFAULTS_FLUID + " gamma nan"),
     ["Fix sphdem/fluid (id fl)", "'gamma'", "finite number", "'nan'"]),
    ("infinite hmax", dict(fluid=DEFAULTS_FLUID + " hmax inf"),
     ["Fix sphdem/fluid (id fl)", "'hmax'", "finite number", "'inf'"]),
    ("infinite guard interval", dict(fluid=DEFAULTS_FLUID + " guard inf"),
     ["Fix sphdem/fluid (id fl)", "'guard'", "finite number", "'inf'"]),
    ("free surface nan", dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 init hydrostatic nan 9.81"),
     ["Fix sphdem/fluid (id fl)", "'init hydrostatic'", "finite number", "'nan'"]),
    # surface tension (pair_style sphdem surface_tension SIGMA [tension_model csf|cohesion]
    # [contact_angle THETA])
    ("negative surface tension", dict(pair="sphdem surface_tension -0.072"),
     ["Pair sphdem", "'surface_tension'", "must be positive", "-0.072"]),
    ("surface tension not a number", dict(pair="sphdem surface_tension water"),
     ["Pair sphdem", "'surface_tension'", "'water'"]),
    ("surface tension without a value", dict(pair="sphdem surface_tension"),
     ["Pair sphdem", "'surface_tension' needs a value"]),
    ("contact angle above 180", dict(pair="sphdem surface_tension 0.072 contact_angle 200"),
     ["Pair sphdem", "'contact_angle'", "0 and 180", "200"]),
    ("contact angle negative", dict(pair="sphdem surface_tension 0.072 contact_angle -10"),
     ["Pair sphdem", "'contact_angle'", "0 and 180", "-10"]),
    ("contact angle nan", dict(pair="sphdem surface_tension 0.072 contact_angle nan"),
     ["Pair sphdem", "'contact_angle'", "finite number", "'nan'"]),
    ("contact angle without surface tension", dict(pair="sphdem contact_angle 60"),
     ["Pair sphdem", "'contact_angle 60'", "needs 'surface_tension SIGMA'"]),
    ("contact angle without boundary particles",
     dict(pair="sphdem surface_tension 0.072 contact_angle 60",
          fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 init hydrostatic 0.002 9.81"),
     ["Pair sphdem", "'contact_angle 60'", "boundary particles", "fix sphdem/fluid fl", "'boundary GROUP'"]),
    # the cohesion's adhesion at boundary particles (tension_model cohesion contact_angle THETA)
    ("cohesion contact angle above 180", dict(pair="sphdem surface_tension 0.072 tension_model cohesion contact_angle 181"),
     ["Pair sphdem", "'contact_angle'", "0 and 180", "181"]),
    ("cohesion contact angle not a number", dict(pair="sphdem surface_tension 0.072 tension_model cohesion contact_angle wet"),
     ["Pair sphdem", "'contact_angle'", "'wet'"]),
    ("cohesion contact angle without boundary particles",
     dict(pair="sphdem surface_tension 0.072 tension_model cohesion contact_angle 60",
          fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 init hydrostatic 0.002 9.81"),
     ["Pair sphdem", "'contact_angle 60'", "boundary particles", "fix sphdem/fluid fl", "'boundary GROUP'"]),
    ("cohesion contact angle without surface tension", dict(pair="sphdem tension_model cohesion contact_angle 60"),
     ["Pair sphdem", "'contact_angle 60'", "needs 'surface_tension SIGMA'"]),
    ("cohesion beyond the pair cutoff", dict(pair="sphdem surface_tension 0.072 tension_model cohesion", fluid=DEFAULTS_FLUID + " hmax 1e-4"),
     ["Pair sphdem", "'surface_tension 0.072'", "beyond the pair cutoff", "raise hmax of fix sphdem/fluid fl"]),
    ("wall density unknown", dict(pair="sphdem surface_tension 0.072 contact_angle 60 wall_density frozen"),
     ["Pair sphdem", "'wall_density'", "'frozen'", "liquid or continuity"]),
    ("wall density liquid without boundary particles",
     dict(pair="sphdem surface_tension 0.072 wall_density liquid",
          fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 init hydrostatic 0.002 9.81"),
     ["Pair sphdem", "'wall_density liquid'", "boundary particles", "fix sphdem/fluid fl", "'boundary GROUP'"]),
    ("wall density without a value", dict(pair="sphdem surface_tension 0.072 wall_density"),
     ["Pair sphdem", "'wall_density' needs liquid or continuity"]),
    # wall_force particles|face and surface_pressure continuity|laplace (docs/theory.md, "Face walls")
    ("wall force unknown", dict(pair="sphdem surface_tension 0.072 contact_angle 60 wall_force mirror"),
     ["Pair sphdem", "'wall_force'", "'mirror'", "particles or face"]),
    ("wall force without a value", dict(pair="sphdem surface_tension 0.072 contact_angle 60 wall_force"),
     ["Pair sphdem", "'wall_force' needs particles or face"]),
    ("face walls without a contact angle", dict(pair="sphdem surface_tension 0.072 wall_force face"),
     ["Pair sphdem", "'wall_force face'", "needs 'contact_angle THETA'"]),
    ("face walls with continuity walls",
     dict(pair="sphdem surface_tension 0.072 contact_angle 60 wall_density continuity wall_force face"),
     ["Pair sphdem", "'wall_force face'", "'wall_density liquid'", "continuity"]),
    ("face walls with the difference form",
     dict(pair="sphdem pressure difference surface_tension 0.072 contact_angle 60 wall_force face"),
     ["Pair sphdem", "'wall_force face'", "'pressure sum'", "difference"]),
    ("surface pressure unknown", dict(pair="sphdem surface_tension 0.072 surface_pressure bounded"),
     ["Pair sphdem", "'surface_pressure'", "'bounded'", "continuity or laplace"]),
    ("surface pressure without a value", dict(pair="sphdem surface_tension 0.072 surface_pressure"),
     ["Pair sphdem", "'surface_pressure' needs continuity or laplace"]),
    ("laplace bound without surface tension", dict(pair="sphdem surface_pressure laplace"),
     ["Pair sphdem", "'surface_pressure laplace'", "'surface_tension SIGMA'", "no surface tension"]),
    ("laplace bound with cohesion",
     dict(pair="sphdem surface_tension 0.072 tension_model cohesion surface_pressure laplace"),
     ["Pair sphdem", "'surface_pressure laplace'", "'tension_model csf'", "cohesion"]),
    ("zero surface tension", dict(pair="sphdem surface_tension 0"),
     ["Pair sphdem", "'surface_tension'", "must be positive", "0"]),
    ("infinite surface tension", dict(pair="sphdem surface_tension inf"),
     ["Pair sphdem", "'surface_tension'", "finite number", "'inf'"]),
    ("unknown tension model", dict(pair="sphdem surface_tension 0.072 tension_model vdw"),
     ["Pair sphdem", "unknown tension_model 'vdw'", "csf or cohesion"]),
    ("tension model without a value", dict(pair="sphdem surface_tension 0.072 tension_model"),
     ["Pair sphdem", "'tension_model' needs csf or cohesion"]),
    ("tension model without surface tension", dict(pair="sphdem tension_model csf"),
     ["Pair sphdem", "'tension_model csf'", "needs 'surface_tension SIGMA'"]),
    ("artificial viscosity nan", dict(pair="sphdem viscosity artificial nan"),
     ["Pair sphdem", "'viscosity artificial'", "finite number", "'nan'"]),
    ("epsmin inf", dict(couple="fl epsmin inf"),
     ["Fix sphdem/couple (id cpl)", "'epsmin'", "finite number", "'inf'"]),
    # the liquid lies at 0.1 .. 1.9 mm: a surface at -1 mm leaves it all at zero depth
    ("free surface below all the liquid",
     dict(fluid="sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 init hydrostatic -0.001 9.81 boundary floor"),
     ["Fix sphdem/fluid (id fl)", "'init hydrostatic'", "z = -0.001", "below all the liquid", "z = 0.0001"]),
    ("grain-fluid pair_coeff none missing", dict(cross=""),
     ["Pair sphdem", "pair_coeff 1 2 is not set", "pair_coeff <grain types> <fluid types> none",
      "grain types 1", "fluid types 2 3"]),
    ("two couplings of the same grains", dict(extra="fix          cpl2 grain sphdem/couple fl coupling one-way"),
     ["Fix sphdem/couple (id cpl2)", "fix sphdem/couple cpl (group 'grain')", "couples fix sphdem/fluid fl already"]),
    ("outlet whose group holds the grain", dict(extra="fix          out all sphdem/outlet fl plane 0 0 0.0025 0 0 1"),
     ["Fix sphdem/outlet (id out)", "group 'all' holds 1 atoms", "not in the group 'sph'", "type 1"]),
    ("outlet plane nan", dict(extra="fix          out fluid sphdem/outlet fl plane 0 0 nan 0 0 1"),
     ["Fix sphdem/outlet (id out)", "'plane'", "finite number", "'nan'"]),
    ("outlet every inf", dict(extra="fix          out fluid sphdem/outlet fl plane 0 0 0.0025 0 0 1 every inf"),
     ["Fix sphdem/outlet (id out)", "'every'", "finite number", "'inf'"]),
    ("inlet axis nan", dict(extra="fix          in fluid sphdem/inlet fl center 0.001 0.001 0.0025 axis 0 nan -1 "
                                  "radius 3e-4 rate 1 ml/min spacing 2e-4 type 2"),
     ["Fix sphdem/inlet (id in)", "'axis'", "finite number", "'nan'"]),
    ("inlet rate inf", dict(extra="fix          in fluid sphdem/inlet fl center 0.001 0.001 0.0025 axis 0 0 -1 "
                                  "radius 3e-4 rate inf ml/min spacing 2e-4 type 2"),
     ["Fix sphdem/inlet (id in)", "'rate'", "finite number", "'inf'"]),
    # the box is 2 mm across (periodic in x and y): a 1.5 mm orifice overlaps itself
    ("inlet wider than the box", dict(extra="fix          in fluid sphdem/inlet fl center 0.001 0.001 0.0025 "
                                            "axis 0 0 -1 radius 1.5e-3 rate 1 ml/min spacing 2e-4 type 2"),
     ["Fix sphdem/inlet (id in)", "radius 0.0015", "beyond the box", "in x", "0 to 0.002"]),
    # box closed in z (-0.6 .. 3 mm): a horizontal orifice reaching past its top
    ("inlet past a closed side", dict(extra="fix          in fluid sphdem/inlet fl center 0.001 0.001 0.0025 "
                                            "axis 1 0 0 radius 8e-4 rate 1 ml/min spacing 2e-4 type 2"),
     ["Fix sphdem/inlet (id in)", "radius 0.0008", "beyond the box", "in z"]),
    # h = 1.5 (m/rho)^(1/3) = 3e-4 m at rho0 near the surface: above the given hmax at the first step
    ("smoothing length above hmax", dict(fluid=DEFAULTS_FLUID + " hmax 2.9e-4"),
     ["Fix sphdem/fluid (id fl)", "exceeds hmax 0.00029", "set 'hmax' to at least"]),
]

# a few of them on two ranks: every rank stops with the same message, nothing hangs
TWO_RANKS = ["infinite coupling width", "grain-fluid pair_coeff none missing", "two couplings of the same grains",
             "outlet whose group holds the grain", "free surface below all the liquid"]


def check_reported(tmp_path, what, changes, words, ranks=1):
    path = tmp_path / "in.bad"
    path.write_text(script(**changes))
    _, proc, _ = run_liggghts(path, workdir=tmp_path, check=False, timeout=120, ranks=ranks)
    out = proc.stdout + proc.stderr
    line = error_line(out)
    assert line is not None, f"{what}: no ERROR line; output tail:\n{out[-1500:]}"
    for w in words:
        assert w in line, f"{what}: '{w}' missing from: {line}"
    if not any("nan" in v for v in changes.values()):  # a nan of the script is quoted
        assert "nan" not in line.lower()
    assert proc.returncode != 0


@pytest.mark.parametrize("what,changes,words", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_reported(tmp_path, what, changes, words):
    check_reported(tmp_path, what, changes, words)


@pytest.mark.parametrize("what,changes,words", [c for c in CASES if c[0] in TWO_RANKS], ids=TWO_RANKS)
def test_bad_input_is_reported_on_two_ranks(tmp_path, what, changes, words):
    check_reported(tmp_path, what, changes, words, ranks=2)


FILLED_PERIODIC_BOX = """
atom_style   granular
atom_modify  map array
communicate  single vel yes
boundary     p p p
newton       off
units        si
region       box block 0 0.001 0 0.001 0 0.001 units box
create_box   1 box
lattice      sc 0.0001 origin 0.5 0.5 0.5
create_atoms 1 box
set          group all diameter 0.0001
set          group all mass 1e-9
pair_style   sphdem surface_tension 0.072
pair_coeff   * *
neighbor     0.00003 bin
fix          fl all sphdem/fluid rho0 1000 mu 1e-3 soundspeed 5
fix          move all nve
timestep     1e-6
run          2
"""


@pytest.mark.parametrize("ranks", [1, 2])
def test_surface_tension_without_a_free_surface_is_refused(tmp_path, ranks):
    """The continuum surface force acts at a free surface: a liquid that fills a periodic box has
    none, and surface_tension there is refused with what to change."""
    (tmp_path / "in.filled").write_text(FILLED_PERIODIC_BOX)
    _, proc, _ = run_liggghts(tmp_path / "in.filled", workdir=tmp_path, ranks=ranks, check=False, timeout=120)
    line = error_line(proc.stdout + proc.stderr)
    assert line is not None, (proc.stdout + proc.stderr)[-1500:]
    for w in ("Pair sphdem", "'surface_tension 0.072'", "fills the periodic box (1 of its volume)", "no free surface"):
        assert w in line, line
    assert proc.returncode != 0


def test_good_small_box_runs(tmp_path):
    """The template itself is valid: the same script without a change runs cleanly."""
    path = tmp_path / "in.good"
    path.write_text(script())
    _, proc, _ = run_liggghts(path, workdir=tmp_path, check=False, timeout=120)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-2000:]
    assert error_line(proc.stdout) is None


def test_coupling_before_fluid_is_refused(tmp_path):
    text = script().replace("fix          cpl grain sphdem/couple fl coupling two-way drag stokes\n", "")
    text = text.replace("fix          fl sph", "fix          cpl grain sphdem/couple fl coupling two-way drag stokes\nfix          fl sph")
    (tmp_path / "in.order").write_text(text)
    _, proc, _ = run_liggghts(tmp_path / "in.order", workdir=tmp_path, check=False)
    line = error_line(proc.stdout)
    assert line is not None and "Fix sphdem/couple (id cpl)" in line and "after fix sphdem/fluid" in line, proc.stdout[-1500:]


def test_a_run_before_the_fluid_fix_says_how_to_settle_grains_dry(tmp_path):
    """A user's first try at inserting grains before the liquid (`run` before fix
    sphdem/fluid exists): the pair style's error names the way that works, the fluid fix on
    the still empty group with its hmax (docs/styles/pair_sphdem.md, Restrictions)."""
    line = error_of(tmp_path, script().replace("fix          fl sph", "run          1\nfix          fl sph"))
    assert "Pair sphdem" in line and "fix sphdem/fluid" in line and "before the first run" in line, line
    assert "'hmax'" in line and "re-issue the group" in line, line


def test_adapt_shrinks_the_step_instead_of_stopping(tmp_path):
    """The Courant case above (dt = 1e-3 against a stable step of ~1.5e-5) with `adapt 0.8`:
    the run goes on at 0.8 x the stable step, never above the script's timestep, and the
    simulated time is the sum of the steps taken (thermo's time stays below 20 x 1e-3)."""
    fluid = DEFAULTS_FLUID + " guard 1 adapt 0.8"
    text = script(fluid=fluid, dt="1e-3").replace("thermo       10", "thermo_style custom step time f_fl[4] dt\nthermo       10")
    path = tmp_path / "in.adapt"
    path.write_text(text)
    _, proc, _ = run_liggghts(path, workdir=tmp_path, check=False, timeout=120)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0 and error_line(out) is None, out[-1500:]
    m = re.search(r"timestep adapted between ([0-9.eE+-]+) and ([0-9.eE+-]+)", out)
    assert m, out[-1500:]
    smallest, ceiling = float(m.group(1)), float(m.group(2))
    assert ceiling == 1e-3 and smallest < 1e-4
    rows = [l.split() for l in out.splitlines() if re.match(r"^\s+20\s", l)]
    step, time, stable, dt = (float(v) for v in rows[-1])
    assert abs(dt - 0.8 * stable) <= 1e-9 * dt, rows[-1]
    assert time < 20 * 1e-4


def test_dense_pack_past_the_coupled_drag_limit_is_stopped(tmp_path):
    """Hard case: grains at (here below) the porosity clamp. A held slab of 100 um grains at
    porosity 0.30 with the clamp lowered to 0.2 (in.cpb_slab, c = 3 m/s, dt = 2e-5 s) blew up
    within 16 steps: the drag that ties the liquid to a dense pack relaxes their relative
    velocity at beta (1/m_p + (1 - eps)/(eps rho_f V_p)), and the explicit, half-step
    extrapolated drag is stable only below dt = 1/that. The guard checks after the first
    step and names the limit; its value is that of the Di Felice drag at rest, beta =
    (1/2) rho_f (pi d^2/4) 23.04 mu/(rho_f d) eps^(1 - 3.7) (the Re -> 0 limit of
    C_d |u_s|, times eps for the superficial slip), at the slab's lattice porosity: within
    3% (the slip at the first step is not zero; the sqrt(Re) term of C_d adds ~1%).
    At dt/3 the same slab runs (measured: 600 steps)."""
    wd, proc, _ = run_liggghts(SCRIPTS / "cpb" / "in.cpb_slab",
                               {"eps": 0.3, "epsmin": 0.2, "damp": 0, "tsettle": 0.002, "nramp": 0, "nmeasure": 0},
                               workdir=tmp_path, check=False, timeout=300)
    line = error_line(proc.stdout)
    assert line is not None and "coupled drag" in line and "epsmin" in line, proc.stdout[-1500:]
    limit = float(re.search(r"limit ([0-9.eE+-]+) at step 1 ", line).group(1))
    eps = float(re.search(r"CPB: porosity ([0-9.eE+-]+)", proc.stdout).group(1))
    d, rho_p, rho_f, mu = 1e-4, 2500.0, 1000.0, 8.9e-4
    volume = math.pi * d ** 3 / 6
    beta = 0.5 * rho_f * math.pi * d * d / 4 * 23.04 * mu / (rho_f * d) * eps ** (1 - 3.7)
    rate = beta * (1 / (rho_p * volume) + (1 - eps) / (eps * rho_f * volume))
    assert abs(limit * rate - 1) < 0.03, (limit, 1 / rate, eps)


def test_pack_at_the_porosity_clamp_with_the_published_reaction_is_stopped(tmp_path):
    """Hard case: grains at the porosity clamp. A held slab at raw porosity 0.30 (the fluid
    sees the clamp, 0.37) with `reaction mean` (the published reaction, which leaves the
    liquid's motion within a coupling kernel free of drag) grew silently: 3e-5 to 1.6e-2 m/s
    in 9 ms and on (docs/validation.md). fix sphdem/couple now stops at the first step the
    grains fill more than 1 - epsmin of the liquid's kernel with that reaction, naming the
    clamp and the local reaction, with which the same slab comes to rest
    (test_cpb.py::test_held_pack_at_the_porosity_clamp_stays_at_rest). The first step is the
    run's setup (step 0), where the coupling is evaluated for the run's first half-kick. The
    raw porosity it names is that of the slab's interior, 1 - pi/6 (d/s)^3 to the kernel
    sum's ~1%."""
    wd, proc, _ = run_liggghts(SCRIPTS / "cpb" / "in.cpb_slab",
                               {"eps": 0.3, "damp": 0, "tsettle": 0.002, "nramp": 0, "nmeasure": 0,
                                "reaction": "mean"},
                               workdir=tmp_path, check=False, timeout=300)
    line = error_line(proc.stdout)
    assert line is not None and "porosity clamp" in line and "reaction local" in line, proc.stdout[-1500:]
    assert re.search(r"at step 0,", line), line
    raw = float(re.search(r"raw porosity ([0-9.eE+-]+) <", line).group(1))
    eps = float(re.search(r"CPB: porosity ([0-9.eE+-]+)", proc.stdout).group(1))
    assert abs(raw - eps) < 0.02, (raw, eps)
