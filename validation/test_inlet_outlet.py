"""fix sphdem/inlet and fix sphdem/outlet: a jet through a 1 mm orifice (in.jet)."""
import numpy as np
import pytest

from common import SCRIPTS, error_of, run_liggghts

DX = 2.0e-4  # in.jet's particle spacing


def load_dump(path):
    lines = open(path).read().splitlines()
    n = int(lines[3])
    a = np.array([[float(v) for v in l.split()] for l in lines[9:9 + n]])
    return a[np.argsort(a[:, 0])]


def jet(tmp_path, ranks=1, **kw):
    wd, proc, _ = run_liggghts(SCRIPTS / "inlet" / "in.jet", kw, ranks=ranks, workdir=tmp_path)
    # what the inlet feeds and the outlet removes is noted: the fluid fix reports no lost atoms
    assert "fluid atoms" not in proc.stdout, proc.stdout[-1500:]
    return np.loadtxt(wd / "jet_volume.dat", comments="#"), load_dump(wd / "jet_final.dump")


def test_liquid_in_the_box_plus_what_left_is_q_t(tmp_path):
    # 100 ml/min for 6 ms: within 1% of Q t (issue); the feed rounds to whole layers of
    # particles (about 80 here), so within half a layer. Measured -0.4%.
    vol, atoms = jet(tmp_path)
    t, inside, fed, removed, _ = vol[-1]
    q = 100e-6 / 60
    assert removed > 0  # the outlet took part of the jet
    assert abs((inside + removed) / (q * t) - 1) < 0.01
    assert abs(fed / (q * t) - 1) < 0.01
    # nothing beyond the outlet plane, and no two particles closer than 0.9 spacings (the
    # feed is a lattice of spacing DX; overlapping particles would start at 0)
    x = atoms[:, 1:4]
    assert x[:, 2].max() <= 0.010
    d2 = ((x[:, None, :] - x[None, :, :]) ** 2).sum(-1)
    np.fill_diagonal(d2, 1.0)
    assert np.sqrt(d2.min()) > 0.9 * DX


def test_600_ml_min_jet_runs_stably(tmp_path):
    """The cell's fastest jet (600 ml/min: 15.6 m/s on the orifice's lattice, c = 156 m/s,
    the time step from the Courant limit) for 2 ms: Q t within 1% (measured +0.09%), and no
    particle faster than the inflow by more than 5% (in free flight gravity only slows it;
    measured 1.0003)."""
    vol, _ = jet(tmp_path, Q=600, tend=0.002)
    t, inside, _, removed, _ = vol[-1]
    assert np.all(np.isfinite(vol))
    assert abs((inside + removed) / (600e-6 / 60 * t) - 1) < 0.01
    u_in = 600e-6 / 60 / (16 * DX * DX)  # 16 feed columns at DX = 0.2 mm
    assert vol[:, 4].max() < 1.05 * u_in


def test_two_ranks_feed_the_same_particles(tmp_path):
    """The orifice straddles the rank boundary: the same particles, positions (m) and
    velocities (m/s) to 1e-12, read from in.jet's final dump at full precision (%.17g; its
    default 6 digits could not tell 1e-8 apart). Measured 4.9e-14 (velocities, of 6.7e-3:
    the sums' order on 2 ranks), 4e-17 (positions)."""
    _, a = jet(tmp_path / "np1")
    _, b = jet(tmp_path / "np2", ranks=2)
    assert a.shape == b.shape
    np.testing.assert_array_equal(a[:, 0], b[:, 0])  # the same ids
    assert np.abs(a - b).max() < 1e-12, np.abs(a - b).max(axis=0)


BAD = """
atom_style granular
atom_modify map array
communicate single vel yes
boundary p p f
newton off
units si
region box block 0 4e-3 0 4e-3 0 4e-3 units box
create_box 1 box
pair_style sphdem
pair_coeff * *
fix fl all sphdem/fluid rho0 1000 mu 1e-3 soundspeed 20 hmax 3.6e-4
timestep {dt}
fix in all sphdem/inlet fl {args}
run 1
"""
GOOD = "center 2e-3 2e-3 0 axis 0 0 1 radius 5e-4 rate 100 ml/min spacing 2e-4 type 1"


@pytest.mark.parametrize("args,dt,words", [
    (GOOD.replace("ml/min", "l/h"), 1e-6, ["sphdem/inlet (id in)", "'l/h'", "m3/s or ml/min"]),
    (GOOD.replace("radius 5e-4", "radius 5e-5"), 1e-6, ["radius 5e-05", "no particle column"]),
    (GOOD.replace("axis 0 0 1", "axis 0 0 0"), 1e-6, ["'axis'", "zero vector"]),
    (GOOD.replace(" type 1", ""), 1e-6, ["needs keyword 'type T'"]),
    (GOOD, 1e-3, ["moves", "spacings per time step", "lower the time step"]),
    (GOOD.replace("center 2e-3 2e-3 0", "center 2e-3 2e-3 9e-3"), 1e-6, ["outside the simulation box"]),
    (GOOD.replace("axis 0 0 1", "axis 0 0 nan"), 1e-6, ["'axis'", "finite number", "'nan'"]),
    (GOOD.replace("radius 5e-4", "radius inf"), 1e-6, ["'radius'", "finite number", "'inf'"]),
    (GOOD.replace("spacing 2e-4", "spacing nan"), 1e-6, ["'spacing'", "finite number", "'nan'"]),
    # the box is 4 mm across: a 2.5 mm orifice overlaps itself across the periodic sides
    (GOOD.replace("radius 5e-4", "radius 2.5e-3"), 1e-6, ["radius 0.0025", "beyond the box", "in x"]),
    (GOOD + " sweep maybe", 1e-6, ["sphdem/inlet (id in)", "'sweep'", "yes or no", "'maybe'"]),
])
def test_inlet_bad_input(tmp_path, args, dt, words):
    line = error_of(tmp_path, BAD.format(args=args, dt=dt))
    for w in words:
        assert w in line, f"'{w}' missing from {line}"


def test_inflow_near_the_sound_speed_is_warned(tmp_path):
    """A user's jet at 100 ml/min (2.60 m/s on the orifice's lattice) into a liquid of c0 = 3
    m/s, the sedimentation scene's: the inlet warns once at setup with the Mach number and the
    sound speed for the 1% rule (c0 = 10 u), where before the first word of it was fix
    sphdem/fluid's hmax error from the rim's expansion (in a pool, 9 steps on). At c0 = 20 m/s
    (u/c0 = 0.13, the shipped jet's 0.12) it is silent."""
    for c0, warned in ((3, True), (20, False)):
        wd = tmp_path / f"c{c0}"
        wd.mkdir()
        (wd / "in.jet").write_text(BAD.format(args=GOOD, dt=1e-6).replace("soundspeed 20", f"soundspeed {c0}"))
        _, proc, _ = run_liggghts(wd / "in.jet", workdir=wd, timeout=120)
        lines = [l for l in proc.stdout.splitlines() if l.startswith("WARNING") and "sound speed" in l]
        assert len(lines) == (1 if warned else 0), proc.stdout[-2000:]
        if warned:
            assert "Fix sphdem/inlet (id in)" in lines[0] and "2.60417 m/s is 0.87" in lines[0], lines[0]
            assert "'soundspeed 26.0417' or 'umax 2.60417'" in lines[0], lines[0]


def test_outlet_needs_one_geometry(tmp_path):
    text = BAD.format(args=GOOD, dt=1e-6).replace("fix in all sphdem/inlet fl " + GOOD,
                                                   "fix out all sphdem/outlet fl every 2")
    line = error_of(tmp_path, text)
    assert "sphdem/outlet (id out)" in line and "exactly one of" in line, line
