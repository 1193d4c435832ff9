"""fix sphdem/fluid `retention SIGMA ANGLE DIAMETER` in a script: liquid in a bed, stretched
below its floor, is held together by the pores' entry pressure; without it the same liquid
spreads at P = 0; 1 and 2 ranks move the atoms alike.

The scene: a periodic box with a fixed bed of 64 grains (d = 0.5 mm on a 0.75 mm simple cubic
lattice, porosity 0.85; not integrated), two-way coupled, and a block of 8^3 liquid atoms at
spacing 0.1 mm in its middle (`init uniform`, `tension no`, `unfilled yes`, no gravity) that
starts expanding, v = K (x - x_c) with K = 125 /s (0.05 m/s at 0.4 mm from the centre).
Continuity stretches the whole block below eps rho0 at 3K. At the plain floor nothing resists:
the block spreads, braked by the drag alone. With the retention (water, 0.072 N/m, 0 degrees
on the grains, p_c = sigma 6 (1 - eps)/(d eps) ~ 160 Pa) its stretched atoms stand at -p_c and
its edge is pulled in at ~p_c/(rho h) ~ 1e3 m/s2, which stops the 0.05 m/s edge within
~0.05 ms; inside a full kernel the uniform -p_c cancels, so the interior goes on expanding
until the edge's pull reaches it. Measured over 2 ms: the RMS radius 3.97 dx at the start,
4.92 dx at the plain floor, 4.16 dx with the retention (a fifth of the growth)."""
import numpy as np

from common import run_liggghts

DX = 1e-4          # liquid spacing
DG = 5e-4          # grain diameter
GRID = 7.5e-4      # grain lattice spacing
L = 4 * GRID       # periodic box
K = 125.0          # initial expansion rate, 1/s
STEPS = 200        # 2 ms at dt = 1e-5 s

SCRIPT = """
atom_style   granular
atom_modify  map array
communicate  single vel yes
boundary     p p p
newton       off
units        si
{processors}
region       box block 0 {L} 0 {L} 0 {L} units box
create_box   2 box
lattice      sc {grid} origin 0.5 0.5 0.5
create_atoms 1 box
region       blob block {lo} {hi} {lo} {hi} {lo} {hi} units box
lattice      sc {dx} origin 0.5 0.5 0.5
create_atoms 2 region blob
group        grain type 1
group        fluid type 2
set          group grain diameter {dg}
set          group grain density 1160
set          group fluid diameter {dx}
set          group fluid mass {m}
fix          m1 all property/global youngsModulus peratomtype 1e7 1e7
fix          m2 all property/global poissonsRatio peratomtype 0.3 0.3
fix          m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.5 0.5 0.5
fix          m4 all property/global coefficientFriction peratomtypepair 2 0.3 0.3 0.3 0.3
pair_style   hybrid gran model hertz tangential history sphdem viscosity laminar
pair_coeff   1 1 gran
pair_coeff   2 2 sphdem
pair_coeff   1 2 none
neighbor     {skin} bin
neigh_modify delay 0
fix          fl fluid sphdem/fluid rho0 1000 mu 1e-3 soundspeed 3 init uniform tension no unfilled {unfilled} {retention}
fix          cpl grain sphdem/couple fl coupling two-way drag difelice hc {hc}
variable     vx atom {K}*(x-{c})
variable     vy atom {K}*(y-{c})
variable     vz atom {K}*(z-{c})
velocity     fluid set v_vx v_vy v_vz
fix          move fluid nve
timestep     1e-5
dump         d fluid custom {steps} atoms.dump id x y z vx vy vz f_fl[2] f_fl[7] f_fl[1] f_fl[4] f_fl[6]
dump_modify  d sort id format "%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g"
thermo       50
run          {steps}
"""


def last_frame(path):
    lines = path.read_text().splitlines()
    start = max(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    data = np.array([l.split() for l in lines[start + 1:] if l.strip()], dtype=float)
    return data[np.argsort(data[:, 0])]


def run(tmp_path, name, retention, ranks=1, steps=STEPS, unfilled="yes"):
    wd = tmp_path / name
    wd.mkdir()
    c = 0.5 * L
    text = SCRIPT.format(processors="processors 2 1 1" if ranks == 2 else "", L=L, grid=GRID, dx=DX, dg=DG,
                         lo=c - 4 * DX, hi=c + 4 * DX - 1e-9, m=1000 * DX ** 3, skin=0.3 * DX, hc=2 * DG,
                         retention=retention, unfilled=unfilled, K=K, c=c, steps=steps)
    (wd / "in.test").write_text(text)
    _, proc, _ = run_liggghts(wd / "in.test", ranks=ranks, workdir=wd)
    return last_frame(wd / "atoms.dump"), proc.stdout


def spread(frame):
    """The liquid's RMS distance from the box centre (no atom wraps: the block stays inside)."""
    x = frame[:, 1:4] - 0.5 * L
    return float(np.sqrt((x ** 2).sum(1).mean()))


def test_retention_holds_stretched_bed_liquid_together_and_two_ranks_agree(tmp_path):
    retain = "retention 0.072 0 {}".format(DG)
    start, _ = run(tmp_path, "start", "", steps=1)
    off, _ = run(tmp_path, "off", "")
    on, _ = run(tmp_path, "on", retain)
    on2, _ = run(tmp_path, "on2", retain, ranks=2)
    assert len(start) == len(off) == len(on) == len(on2) == 512
    r0, roff, ron = spread(start), spread(off), spread(on)
    print(f"RMS spread: start {r0 / DX:.4f} dx, plain floor {roff / DX:.4f} dx, retention {ron / DX:.4f} dx")
    # at the plain floor the block expands; braked by the drag only, its RMS radius grows by
    # at least K t r0 x exp(-drag t) ~ 0.2 r0 over 2 ms (difelice at eps 0.85: ~130 /s) ...
    assert roff - r0 > 0.15 * r0, (r0, roff)
    # ... and at P = 0 throughout: nothing is in tension
    assert np.all(off[:, 7] >= 0.0)
    # with the retention the stretched liquid stands at -p_c and is pulled back together
    assert np.any(on[:, 7] < 0.0)
    # (measured 0.19 of the plain floor's growth: the interior's expansion before the pull
    # reaches it)
    assert ron - r0 < 0.25 * (roff - r0), (r0, roff, ron)
    # create_atoms numbers the lattice by rank, so the 2 ranks' atoms are matched by place
    gap = np.sqrt(((on2[:, None, 1:4] - on[None, :, 1:4]) ** 2).sum(-1)).min(axis=1)
    assert gap.max() < 1e-10 * DX, gap.max() / DX


def test_unfilled_kernel_bounds_the_share_and_two_ranks_agree(tmp_path):
    """`unfilled kernel` on the same stretched block: every atom's unfilled share is within its
    kernel's empty share, u <= (1 - F) eps rho0. Here continuity's record of the spreading is
    close to the kernel's own (the block spreads as a whole: at the end, with `unfilled yes`,
    the shares stand 0.06 eps rho0 or more below 1 - F), so the bound binds at most briefly
    (the positions are `unfilled yes`'s exactly: the atoms stand at P = 0 either way); where the record outlasts the spreading it binds (the unit test
    UnfilledKernelBoundsTheShareByTheKernelsEmptyShare). 2 ranks put every atom where 1 rank
    does."""
    free, _ = run(tmp_path, "yes", "")
    bounded, _ = run(tmp_path, "kernel", "", unfilled="kernel")
    bounded2, _ = run(tmp_path, "kernel2", "", ranks=2, unfilled="kernel")
    def excess(frame):  # unfilled share above the kernel's empty share, in eps rho0
        u, eps, fill = frame[:, 8], frame[:, 10], frame[:, 11]
        return u / (eps * 1000.0) - np.clip(1.0 - fill, 0.0, 1.0)
    print(f"largest share above the kernel's empty share: yes {excess(free).max():.3f}, kernel {excess(bounded).max():.3f}")
    assert excess(bounded).max() <= 1e-9
    assert excess(free).max() < 0.0
    print(f"largest position difference against unfilled yes: {np.abs(bounded[:, 1:4] - free[:, 1:4]).max() / DX:.2e} dx")
    gap = np.sqrt(((bounded2[:, None, 1:4] - bounded[None, :, 1:4]) ** 2).sum(-1)).min(axis=1)
    assert gap.max() < 1e-10 * DX, gap.max() / DX
