"""input_scripts/sedimentation/in.settling_grains: a user's scene, the stock packing tutorial's
grains inserted dry, then water made around them (fix sphdem/fluid declared on its empty
group, `init hydrostatic` applied at the run after the water exists), two-way coupling with
Di Felice drag and `reaction residual` (docs/validation.md, "A few grains settling")."""
import math

import numpy as np

import cpb
from common import SCRIPTS, run_liggghts, thermo_rows

NGRAINS = 4
VOLUME = math.pi * cpb.D ** 3 / 6  # the scene's grains: cpb's (and sps's) d, rho_p, and water


def test_grains_settle_at_the_drag_laws_terminal_velocity(tmp_path):
    """Three things the scene shows, from its thermo rows:
    - at the first step the water is at rest in its hydrostatic start, so the grains' fluid
      force is their buoyancy, N rho_f g V: measured +0.24% (the pressure gradient's kernel
      sums at hc = 2.5 dx, 1 mm below the free surface); 1%. Without the start (the init spent
      on the empty first run, as before) it was 0 and the water fell at g t;
    - the water stays at rest but for the grains' own induced flow, at most the self-induced
      slip 0.23 (d/hc) u_t = 4.6% of u_t (docs/theory.md, "Self-induced velocity"): measured
      2.7% (2.1e-4 m/s); below 10% of u_t;
    - the grains' mean velocity over the last 2 ms (5.1-6.4 t_d) is the Di Felice terminal
      velocity of a single grain (eps -> 1), 7.609 mm/s at Re 0.86: measured +0.23%. Tolerance
      2%: each of the 4 grains, all within one another's kernels, adds its own self-induced
      share, N 0.23 (d/hc)(1 - exp(-nu t/(0.39 hc^2))) = 1.6% at 10 ms, and the approach to
      terminal is within 0.3% by 5 t_d; Stokes drag in its place would be 23% fast. Runs in 10-30 s."""
    _, proc, wall = run_liggghts(SCRIPTS / "sedimentation" / "in.settling_grains", workdir=tmp_path, timeout=600)
    names, rows = thermo_rows(proc.stdout)  # the water's run: the dry one has no Time column
    table = np.array(rows)
    col = {n: i for i, n in enumerate(names)}
    t, force, vz, umax = (table[:, col[n]] for n in ("Time", "cpl[3]", "vg", "fl[2]"))
    buoyancy = NGRAINS * cpb.RHO_F * cpb.G * VOLUME
    u_t = cpb.terminal_velocity(1.0)
    late = t >= t[-1] - 2e-3
    print(f"buoyancy {force[0]:.5g} N against {buoyancy:.5g} ({force[0] / buoyancy - 1:+.2%}); largest water speed "
          f"{umax.max():.3g} m/s ({umax.max() / u_t:.1%} of u_t); grains {-vz[late].mean():.5g} m/s against "
          f"{u_t:.5g} ({-vz[late].mean() / u_t - 1:+.2%}); {wall:.1f} s")
    assert abs(force[0] / buoyancy - 1) < 0.01
    assert umax.max() < 0.1 * u_t
    assert abs(-vz[late].mean() / u_t - 1) < 0.02
