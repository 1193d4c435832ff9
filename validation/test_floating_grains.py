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
import math

import numpy as np

from common import SCRIPTS, run_liggghts

SCRIPT = SCRIPTS / "grain_wetting" / "in.floating"
SIGMA, D, RHOP, G = 0.072, 0.5e-3, 2500.0, 9.81
ZS, HC = 4e-3, 1e-3                 # the pool's surface and the coupling width
MASS = RHOP * math.pi / 6 * D ** 3
AREA = SIGMA * math.pi * D ** 2      # sigma pi d^2, the unit of the interface energy
TSPLIT, TEND = 0.006, 0.012          # restart written at TSPLIT after the insertion
NDUMP = 20


def energy(phi, angle):
    return AREA * (phi ** 2 - phi * (1 + math.cos(math.radians(angle))))


def thermo(stdout):
    """The thermo rows after the insertion (the run with 12 more atoms), by step."""
    rows = {}
    for line in stdout.splitlines():
        w = line.split()
        if len(w) == 12 and w[0].isdigit() and w[2] == "1596":
            rows[int(w[0])] = np.array([float(x) for x in w])
    return rows


def grains(path):
    """{id: (type, rows of step, z, vz, phi)} from grains.dump."""
    lines, out, i = path.read_text().splitlines(), {}, 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step, n = int(lines[i + 1]), int(lines[i + 3])
            for line in lines[i + 9:i + 9 + n]:
                v = line.split()
                out.setdefault(int(v[0]), (int(v[1]), []))[1].append([step] + [float(x) for x in v[2:]])
            i += 9 + n
        else:
            i += 1
    return {k: (t, np.array(r)) for k, (t, r) in out.items()}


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

    # the physics, grain by grain, from the unbroken run's dump
    deepest, bounds = [], []
    for gid, (gtype, r) in grains(unbroken / "grains.dump").items():
        step, z, vz, phi = r.T
        angle = 60.0 if gtype == 3 else 120.0
        wet = np.nonzero(phi > 0)[0]
        assert len(wet), gid
        k0 = wet[0]                       # the first dump line with the kernel in the liquid
        if angle == 120.0:
            kmax = int(np.argmax(phi))
            # it never goes under, and turns back (moves up after its deepest point)
            assert phi[kmax] < 0.99 and vz[kmax:].max() > 0, (gid, phi[kmax], vz[-1])
            # energy: what it brings (kinetic at first contact, its weight's work down to its
            # deepest point) is what the interface takes, E(phi) - E(0) = sigma pi d^2 (phi^2 -
            # phi/2), plus what drag and buoyancy take: the deepest phi is at most the root of
            # E(phi) = budget, the whole budget spent on the interface
            budget = 0.5 * MASS * vz[k0] ** 2 + MASS * G * (z[k0] - z[kmax])
            roots = np.roots([AREA, -AREA * (1 + math.cos(math.radians(angle))), -budget])
            bound = float(max(roots.real))
            deepest.append(phi[kmax])
            bounds.append(bound)
            print(f"grain {gid} (120): first contact at {vz[k0]:+.3f} m/s, deepest phi {phi[kmax]:.3f} "
                  f"(energy bound {bound:.3f}), then up at {vz[kmax:].max():+.3f} m/s")
            assert budget < energy(1.0, angle) - energy(0.25, angle)  # the barrier's height
        else:
            # it goes under: its kernel fills (phi 1) and it passes below the surface by h_c
            print(f"grain {gid} (60): first contact at {vz[k0]:+.3f} m/s, phi max {phi.max():.3f}, "
                  f"lowest z {z.min() * 1e3:.2f} mm")
            assert phi.max() > 0.99 and z.min() < ZS - HC, (gid, phi.max(), z.min())
    # the median 120-degree grain's deepest phi against its bound. Drag and buoyancy take ~0.03
    # and ~0.01 off it (Stokes drag 3 pi mu d v on half the grain over the ~2 mm of the path,
    # 1.6e-9 J, and the displaced liquid's weight, 5e-10 J, over dE/dphi ~ 0.95 sigma pi d^2):
    # within [bound - 0.08, bound + 0.02] (0.02: the dump's sampling). A barrier half or twice
    # as high would put it 0.1-0.2 outside. The median, because a grain that a neighbour's
    # wake pushes (one of six in this pour, measured) goes deeper than its own budget takes it.
    # Measured: bound - 0.014 to - 0.046 for five grains, + 0.17 for the pushed one.
    gap = float(np.median(np.array(deepest) - np.array(bounds)))
    print(f"median deepest phi - bound: {gap:+.3f}")
    assert -0.08 <= gap <= 0.02
