"""SPH surface tension (pair_style sphdem surface_tension, issue 21 section 2): what holds at a CI
size. The bad-input cases are in test_errors.py; the droplet cases (sph-laplace,
sph-droplet-oscillation in surface_tension.py) do not meet their tolerances yet and are run by
`validation/run.py` only (docs/validation.md, "Surface tension")."""
import numpy as np
import pytest

from common import run_liggghts
from small_box import script

import surface_tension
import virial


def test_small_box_with_the_continuum_surface_force_runs(tmp_path):
    """The grain-and-liquid small box (a floor of boundary particles, a grain, gravity) with the
    default surface-tension model, the continuum surface force, runs and says so."""
    (tmp_path / "in.st").write_text(script(pair="sphdem viscosity laminar surface_tension 0.072"))
    _, proc, _ = run_liggghts(tmp_path / "in.st", workdir=tmp_path)
    assert "Pair sphdem: surface tension 0.072 N/m, continuum surface force at the free surface" in proc.stdout


def test_small_box_with_cohesion_and_contact_angle_runs(tmp_path):
    """The grain-and-liquid small box with the pairwise cohesion and a contact angle on its floor
    of boundary particles runs and reports the pair strength the mean-field relation gives:
    s = sigma dx/(C kappa^5), C = pi/15680, kappa = 3, wall pairs at (1 + cos 60)/2 = 0.75."""
    (tmp_path / "in.st").write_text(script(pair="sphdem viscosity laminar surface_tension 0.072 "
                                                "tension_model cohesion contact_angle 60"))
    _, proc, _ = run_liggghts(tmp_path / "in.st", workdir=tmp_path)
    line = next(l for l in proc.stdout.splitlines() if l.startswith("Pair sphdem: surface tension"))
    assert "0.072 N/m" in line and "contact angle 60" in line and "wall pairs x 0.75" in line, line


def test_flat_layer_bulk_pressure_is_the_lattice_virial():
    """A flat periodic layer (in.slab, 20 layers of the simple cubic lattice, dx = 0.1 mm,
    sigma = 0.072): its core pressure is the EOS's answer to the cohesion's bulk virial on the
    lattice, -(n/6) sum_r r F(r) = -0.5615 sigma/dx (0 in the continuum, by the profile's zero
    third moment), i.e. 404.3 Pa. Measured: see FLAT_TOLERANCE."""
    res = surface_tension.flat_layer()
    assert abs(res["p_core"] / res["lattice_prediction"] - 1) < surface_tension.FLAT_TOLERANCE, res


@pytest.mark.validation
def test_droplet_core_virial_pressure_is_the_stress_balance():
    """The measurement sph-laplace now uses (validation/virial.py): the resting droplet's core
    pressure from the atoms' virial (SPH pressure pairs + cohesion pairs + kinetic) against the
    pressure jump that the same per-atom stresses carry across the surface by the radial
    balance, 2 int (P_N - P_T)/r dr. Both are the mechanical pressure; they agree to the
    ringing's share (measured R = 8 dx: 216 Pa mean against 222 Pa, 2.6%; tolerance 5%). The
    droplet itself misses 2 sigma/R by +21% (docs/validation.md): not asserted here."""
    d = surface_tension.droplet(8, ndump=6, keep_snapshots=True, model="cohesion")
    jumps = [virial.drop_tension(s, surface_tension.SIGMA)[2] for s in d["snapshots"]]
    assert abs(d["virial"]["total"] / np.mean(jumps) - 1) < 0.05, (d["virial"], jumps)
