"""Grains poured onto a pool, as a new user sets the scene up (input_scripts/grain_wetting/
in.floating: the stock packing tutorial's insertion plus an SPH pool with surface tension and
grains with a contact angle by type). Grains are inserted during the run, the run goes on 2
ranks, and a restart is continued on 1: the checks follow the state, not the set-up.

The physics checked: a grain at the surface has the energy sigma pi d^2 [phi^2 - phi (1 + cos
theta)] (phi the liquid's share of its kernel; docs/theory.md, "A grain at the liquid's free
surface"). A 120-degree grain (rest at phi = 0.25) meets a barrier of 0.5625 sigma pi d^2 =
3.2e-8 J before the bulk, about three times what it brings (1.1e-8 J at 0.36 m/s, plus its
weight's work): it turns back. A 60-degree grain's barrier between its rest (phi = 0.75) and
the bulk is 0.0625 sigma pi d^2 = 3.5e-9 J, a third of what it brings: it goes under."""
import numpy as np
import pytest

from common import run_liggghts
from floating_grains import GAP_TOL, HC, SCRIPT, TEND, NDUMP, ZS, grain_paths, thermo

TSPLIT = 0.006                       # restart written at TSPLIT after the insertion


@pytest.mark.long  # started first (conftest.py)
def test_poured_grains_bounce_or_go_under_by_their_angle_and_a_restart_continues_on_one_rank(tmp_path):
    unbroken = tmp_path / "unbroken"
    split = tmp_path / "split"
    _, pc, _ = run_liggghts(SCRIPT, {"tend": TEND, "ndump": NDUMP, "nthermo": 100}, ranks=2, workdir=unbroken)
    _, pa, _ = run_liggghts(SCRIPT, {"tend": TSPLIT, "save": 1, "nthermo": 100}, ranks=2, workdir=split)
    _, pb, _ = run_liggghts(SCRIPT, {"tend": TEND - TSPLIT, "resume": 1, "nthermo": 100}, ranks=1, workdir=split)

    # the 12 grains arrive during the run, on 2 ranks, and none is lost (thermo_modify lost error)
    c = thermo(pc.stdout)
    assert len(c) > 10 and "inserted 12 particle templates" in pc.stdout

    # the restart, continued on another number of ranks, against the unbroken run: to round-off
    # (the sums add the same terms in another order, and the differences grow with the flow).
    # Each column against its largest value over the rows, the three fluid-force components
    # against the largest of them (x and y are near-cancelling sums). Measured 1e-8 (the
    # largest liquid speed 8e-9, the forces 4e-8, the mean heights 1e-10) over 1,200 steps;
    # before a run's setup gave the grains the coupling's forces, 1e-3 to 2e-2.
    b = thermo(pb.stdout)
    common = sorted(set(b) & set(c))
    assert len(common) >= 10
    cols = ["f_fl[1]", "f_fl[2]", "f_cpl[1]", "f_cpl[2]", "f_cpl[3]", "zmean1", "zmean2", "n1", "n2"]
    full = np.array([c[s][3:] for s in common])
    cont = np.array([b[s][3:] for s in common])
    scale = np.abs(full).max(axis=0) + 1e-300
    scale[2:5] = scale[2:5].max()
    rel = (np.abs(cont - full) / scale).max(axis=0)
    print("restart on 1 rank against the unbroken 2-rank run:", dict(zip(cols, np.round(rel, 12))))
    assert rel.max() < 1e-6

    # the physics, grain by grain, from the unbroken run's dump (floating_grains.grain_paths)
    paths = grain_paths(unbroken / "grains.dump")
    assert len(paths) == 12 and all(p["wetted"] for p in paths)
    gaps = []
    for p in paths:
        if p["angle"] == 120.0:
            # it never goes under, and turns back (moves up after its deepest point); what it
            # brings is less than the barrier between its rest and the bulk
            print(f"grain {p['id']} (120): first contact at {p['v_contact']:+.3f} m/s, deepest phi "
                  f"{p['phi_deepest']:.3f} (energy bound {p['bound']:.3f}), then up at {p['v_up']:+.3f} m/s")
            assert p["phi_deepest"] < 0.99 and p["v_up"] > 0, p
            assert p["budget"] < p["barrier"], p
            gaps.append(p["phi_deepest"] - p["bound"])
        else:
            # it goes under: its kernel fills (phi 1) and it passes below the surface by h_c
            print(f"grain {p['id']} (60): first contact at {p['v_contact']:+.3f} m/s, phi max "
                  f"{p['phi_max']:.3f}, lowest z {p['z_min'] * 1e3:.2f} mm")
            assert p["phi_max"] > 0.99 and p["z_min"] < ZS - HC, p
    # the median 120-degree grain's deepest phi against its energy bound: drag and buoyancy take
    # ~0.03 and ~0.01 off it, so within GAP_TOL = [-0.08, +0.02] (+0.02: the dump's sampling;
    # floating_grains' docstring). A barrier half or twice as high would put it 0.1-0.2 outside.
    # Measured: bound - 0.014 to - 0.046 for five grains, + 0.17 for one pushed by a neighbour's wake.
    gap = float(np.median(gaps))
    print(f"median deepest phi - bound: {gap:+.3f}")
    assert GAP_TOL[0] <= gap <= GAP_TOL[1]


def test_the_verdict_fails_a_grain_that_went_the_wrong_way_or_a_bound_that_does_not_hold():
    """floating_grains.verdict on made-up paths (no run): the case's pass/fail can fail."""
    up = {"angle": 120.0, "wetted": True, "phi_deepest": 0.72, "bound": 0.75, "v_up": 0.3,
          "budget": 1.1e-8, "barrier": 3.2e-8}
    down = {"angle": 60.0, "wetted": True, "phi_max": 1.0, "z_min": ZS - 2 * HC}
    from floating_grains import verdict
    good = [dict(up) for _ in range(6)] + [dict(down) for _ in range(6)]
    assert verdict(good)["passed"] and abs(verdict(good)["gap"] + 0.03) < 1e-12
    sank = [dict(p) for p in good]
    sank[0]["phi_deepest"] = 1.0                      # a 120-degree grain under the surface
    assert not verdict(sank)["bounced_120"] and not verdict(sank)["passed"]
    floated = [dict(p) for p in good]
    floated[7]["phi_max"] = 0.8                       # a 60-degree grain held at the surface
    assert not verdict(floated)["under_60"] and not verdict(floated)["passed"]
    shallow = [dict(p, phi_deepest=p["bound"] - 0.12) if p["angle"] == 120.0 else p for p in good]
    assert not verdict(shallow)["passed"]             # a barrier twice as high: 0.12 below its bound
