"""The stirred vessel (input_scripts/mixer/in.mixer) as a user runs it, on 2 ranks: STL vessel
and impeller (fix move/mesh), grains by fix insert/pack, lattice fluid. validation/mixer.py."""
import numpy as np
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


@pytest.mark.xdist_group("mixer")
def test_mixer_restart_on_another_number_of_ranks_continues_the_run(tmp_path):
    """0.05 s on 2 ranks written to a restart (`-var save 1`), continued on 1 rank for 0.05 s
    (`-var resume 1`), against the same 0.1 s unbroken on 2 ranks: the lattice, the meshes'
    covering, the grains and the insertion fix's record come back, so every thermo row of the
    continued run equals the unbroken one's to round-off (measured 1.6e-14 of each quantity's
    largest value, a vector's by its largest component, the masses created by the fluid's mass:
    the rank count changes only the order of the global sums; 1e-12), the
    continued run meets the same balances as a fresh one, and nothing is inserted again."""
    first = mixer.run(ranks=2, tend=0.05, workdir=tmp_path / "run", variables={"save": 1})
    cont = mixer.run(ranks=1, tend=0.05, workdir=tmp_path / "run", variables={"resume": 1})
    full = mixer.run(ranks=2, tend=0.1, workdir=tmp_path / "full")
    rows = {int(r[0]): r for r in full["rows"]}
    assert cont["grains"] == first["grains"] == full["grains"] >= 4, (cont, first, full)
    largest = np.abs(full["rows"]).max(axis=0)  # columns: mixer.COLUMNS
    scale = largest.copy()
    for vector in ([4, 5, 6], [7, 8, 9, 10, 11, 12], [14, 15, 16]):  # momentum, forces on meshes, on grains
        scale[vector] = largest[vector].max()
    scale[[17, 18]] = largest[3]  # the masses created, against the fluid's
    compared = 0
    for r in cont["rows"][1:]:  # the first row is the restart's setup, before any LB step
        ref = rows[int(r[0])]
        np.testing.assert_array_less(np.abs(r[3:] - ref[3:]), 1e-12 * scale[3:] + 1e-300)
        compared += 1
    assert compared == 50, compared
    assert cont["mass_drift"] < 1e-12 and cont["momentum_drift"] < 1e-12, cont
    assert cont["grains_inside"] and cont["fluid_nodes_outside"] == 0, cont
