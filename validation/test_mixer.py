"""The stirred vessel (input_scripts/mixer/in.mixer) as a user runs it, on 2 ranks: STL vessel
and impeller (fix move/mesh), grains by fix insert/pack, lattice fluid. validation/mixer.py."""
import pytest

import mixer


@pytest.mark.xdist_group("mixer")
def test_mixer_keeps_mass_and_momentum_and_nothing_leaks():
    """0.15 s (3000 DEM steps, 150 LB steps, the impeller a fifth of a turn) on 2 ranks:
    - the fluid mass is its start plus what the grains' and the impeller's covering created,
      to round-off (measured 7e-15 relative; 1e-12): every (un)covering and moving link counted;
    - the fluid momentum plus the impulse given to vessel, impeller and grains is constant to
      round-off (measured 3e-14 of the largest momentum; 1e-12): the forces reported are the
      momentum the fluid lost;
    - all the grains inserted are still in the vessel (none lost, none through its wall by more
      than a contact overlap), and no lattice node beyond the vessel wall holds fluid;
    - the fluid brakes the impeller: its torque about the axis opposes the turn (measured
      -2.7e-5 N m; a Stokes estimate for the paddle gives ~ -1.4e-5)."""
    r = mixer.run(ranks=2, tend=0.15)
    assert r["grains_inserted"] >= 4 and r["grains"] == r["grains_inserted"], r
    assert r["mass_drift"] < 1e-12, r
    assert r["momentum_drift"] < 1e-12, r
    assert r["grains_inside"] and r["fluid_nodes_outside"] == 0, r
    assert r["impeller_torque_mean"] < 0.0, r
