"""Poppy-seed dispersion cell (Harting et al., Eur. Phys. J. Special Topics 223 (2014) 2253,
section 3.4; geometry, materials and rates in docs/theory.md, "Reference cases";
input_scripts/poppy_seed/in.cell).

poppy-seed-quick  a short span for CI: 0.5 g of seeds settled dry, then 20 ms of injection
                  at 100 ml/min. The injected liquid (in the cell plus what left through the
                  top) must be Q t within 1%, no seed may leave the cell, nothing may be NaN.
poppy-seed        one flow rate (--flow-rate Q, ml/min) at full bed mass: the run's record, its
                  classification (jet breakthrough or bottom-up impregnation, classify()), the
                  free surface's rise and flatness, the lifted fraction, snapshots as PNG side
                  views (render_cell.py) and VTK. sweep() runs the issue's five rates.
"""
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from common import SCRIPTS, run_liggghts
import render_cell

R_CELL, H_CELL = 11.5e-3, 30.0e-3
TOLERANCE = 0.01  # issue: injected volume within 1% of Q t


def quick(ranks=1, workdir=None, Q=100.0, mesh=False, tension=0.0, sigma=0.0, angle=0.0, relperm="no", unfilled="no",
          shifting="no", ndump=0):
    """mesh: the liquid's walls from the cell's STL (in.cell's cellmesh 1) instead of regions;
    tension, sigma, angle and relperm: in.cell's resolved surface tension, the pores' suction
    and the drag of partly wetted seeds; shifting: fix sphdem/fluid's (no or the parting
    distance); ndump: snapshots over the span (clumping_history reads them)."""
    import tempfile
    wd = Path(workdir or tempfile.mkdtemp(prefix="fluids_cell_"))
    wd.mkdir(parents=True, exist_ok=True)
    extra = {}
    if mesh:
        sys.path.insert(0, str(SCRIPTS / "poppy_seed"))
        import make_cell_stl
        make_cell_stl.make_stl.write(wd / "cell.stl", make_cell_stl.cell(R_CELL * 1e3, H_CELL * 1e3, 0.5, 1.5))
        extra = {"cellmesh": 1, "cellstl": "cell.stl"}
    wd, proc, wall = run_liggghts(SCRIPTS / "poppy_seed" / "in.cell",
                                  {"Q": Q, "mgrain": 0.5, "tsettle": 0.1, "tinject": 0.02, "tension": tension,
                                   "sigma": sigma, "angle": angle, "relperm": relperm, "unfilled": unfilled, "shifting": shifting,
                                   "ndump": ndump, **extra},
                                  ranks=ranks, workdir=wd, timeout=1800)
    rec, _ = read_record(wd)
    t, inside, fed, removed, seeds = (rec[c][-1] for c in ("t", "liquid_volume", "fed_volume", "removed_volume",
                                                           "seeds"))
    qt = Q * 1e-6 / 60 * t
    err = (inside + removed) / qt - 1
    finite = all(bool(np.all(np.isfinite(col))) for col in rec.values())
    kept = bool(np.all(rec["seeds"] == rec["seeds"][0]) and rec["seed_zmax"].max() < H_CELL
                and rec["seed_rmax"].max() < R_CELL)
    passed = abs(err) <= TOLERANCE and finite and kept
    # the mean feed rate over the span (least squares through the record): the fed volume
    # itself steps by whole layers (0.9-1.5% of Q t at 20 ms), so two runs' end values differ
    # by the phase of that sawtooth, their rates do not
    fed_rate = float(np.polyfit(rec["t"], rec["fed_volume"], 1)[0]) if len(rec["t"]) >= 2 else None
    return {"case": "poppy-seed-quick", "passed": bool(passed), "error": abs(err), "tolerance": TOLERANCE,
            "wall_s": round(wall, 2), "ranks": ranks, "resolution": 5e-4, "resolution_meaning": "dx (m)",
            "flow_rate_ml_min": Q, "t": t, "injected_volume": inside + removed, "fed_volume": fed, "q_t": qt,
            "fed_rate": fed_rate, "q": Q * 1e-6 / 60,
            "signed_error": err, "seeds": int(seeds), "seeds_kept": kept, "finite": finite,
            "substeps": substeps_of(wd), "walls": walls_of(proc.stdout), "tension": tension, "sigma": sigma,
            "angle": angle, "relperm": relperm, "unfilled": unfilled, "shifting": shifting, "cost": cost_split(wd),
            "_record": {k: v.tolist() for k, v in rec.items()}}


def walls_of(stdout):
    """The boundary particles the cell's walls got (region or mesh)."""
    import re
    m = re.search(r"created (\d+) boundary particles", stdout) or re.search(r"Created (\d+) atoms\s*$", stdout, re.M)
    return int(m.group(1)) if m else None


def substeps_of(workdir):
    """The DEM steps per fluid step that in.cell chose (fix sphdem/fluid's substeps)."""
    return int(cell_line(workdir).split("fluid steps of")[1].split()[0])


COLUMNS = ("t", "liquid_volume", "fed_volume", "removed_volume", "seeds", "seed_zmax", "seed_rmax", "lifted",
           "jet_height", "rim_height", "axis_level", "rim_level")
RHO_SEED = 1160.0
LIFTED = 0.01  # a jet has lifted 1% of the seeds above the dry bed before the bed is immersed


def cell_line(workdir):
    """in.cell's line on the dry bed: "CELL: dry bed top Z m, Q ml/min, fluid steps of N DEM steps"."""
    return next(l for l in (Path(workdir) / "log.liggghts").read_text().splitlines() if l.startswith("CELL: dry bed top"))


def read_record(workdir):
    """The columns of in.cell's record and the dry bed's top (from its title line)."""
    bed_top = float(cell_line(workdir).split()[4])
    data = np.loadtxt(Path(workdir) / "cell.dat", comments="#", ndmin=2)
    return {c: data[:, k] for k, c in enumerate(COLUMNS)}, bed_top


def pore_volume(bed_top, mgrain):
    """The dry bed's pores: the cell's volume up to the bed top less the seeds' volume."""
    return np.pi * R_CELL ** 2 * bed_top - mgrain * 1e-3 / RHO_SEED


def classify(rec, bed_top, mgrain, grain=1.1e-3):
    """Jet breakthrough: liquid on the axis two seed diameters above the dry bed's top, and
    more than 1% of the seeds lifted a diameter above it, while there is less liquid in the
    cell than the bed's pores hold: the jet has opened a channel and disperses the bed
    before it is immersed. Otherwise bottom-up impregnation (the review: the grains barely
    move until the bed is immersed)."""
    before_immersion = rec["liquid_volume"] < pore_volume(bed_top, mgrain)
    through = (rec["jet_height"] > bed_top + 2 * grain) & (rec["lifted"] > LIFTED) & before_immersion
    return "jet" if through.any() else "bottom-up"


# The free surface is flat where the axis and rim levels differ by less than this share of
# the dry bed's top (one seed diameter in a 15 mm bed is 7%), and its rise nearly linear
# where a straight line leaves less than 2% of the levels' variance (R^2 >= 0.98).
FLAT_WITHIN = 0.05
LINEAR_R2 = 0.98


def surface_rise(rec, bed_top, within=FLAT_WITHIN):
    """How the liquid rises while it is in the bed, over the records where liquid has reached
    the rim and stays below the bed top. In the cell the liquid first stands as a dome over
    the orifice, so the flat phase is the longest stretch of records over which the axis and
    rim levels stay within `within` of the bed top of each other. Returns a dict:
    t_flat (start of the flat phase, None if there is none), flat_span (its duration),
    rate (the rim level's rise over it, m/s) and r2 (R^2 of a straight line through it;
    None for fewer than 3 records), flatness (the largest level difference over the bed top
    across all wet records, the dome included)."""
    out = {"t_flat": None, "flat_span": 0.0, "rate": None, "r2": None, "flatness": None}
    wet = (rec["rim_level"] > 0) & (rec["rim_level"] < bed_top)
    if not wet.any():
        return out
    t, rim, axis = rec["t"][wet], rec["rim_level"][wet], rec["axis_level"][wet]
    gap = np.abs(axis - rim) / bed_top
    out["flatness"] = float(gap.max())
    # the longest stretch of consecutive records within `within`
    best, start = (0, 0), None
    for k, close in enumerate(np.append(gap <= within, False)):
        if close and start is None:
            start = k
        elif not close and start is not None:
            if k - start > best[1] - best[0]:
                best = (start, k)
            start = None
    first, end = best
    if end == first:
        return out
    out["t_flat"], out["flat_span"] = float(t[first]), float(t[end - 1] - t[first])
    if end - first >= 3:
        tt, z = t[first:end], rim[first:end]
        coef = np.polyfit(tt, z, 1)
        fit = np.polyval(coef, tt)
        out["rate"] = float(coef[0])
        out["r2"] = float(1 - np.sum((z - fit) ** 2) / max(np.sum((z - z.mean()) ** 2), 1e-300))
    return out


# The criterion for the wetted region at 100 ml/min: liquid over pore volume above
# 0.8 behind the front, and the front advancing at the pace of a saturated one (the level at
# Q/(A eps) once it is flat) within 20%.
SATURATED = 0.8
FRONT_PACE_WITHIN = 0.2
RHO_LIQUID = 997.0  # in.cell's rhof: a liquid atom's volume is its mass over it
# The share of the liquid inside the front, and how far behind the front the saturation is
# taken: the front of liquid in a bed of 1.1 mm seeds is rough on the scale of a seed.
FRONT_SHARE = 0.9
BEHIND = 1.1e-3


class PoreGrid:
    """The dry bed's pores on a regular grid of points (spacing `step`) in the cell below
    `top`: each point is solid when it lies inside a seed. Pore volumes of regions are then
    counts of open points times step^3 (exact as step -> 0; at 0.2 mm the volume of a 1.1 mm
    seed is resolved to ~1%, and a region of many seeds to much better)."""

    def __init__(self, seeds, diameter, top, step=2e-4, r_cell=R_CELL):
        n = int(np.ceil(r_cell / step))
        axis = (np.arange(-n, n) + 0.5) * step
        zs = (np.arange(int(np.ceil(top / step))) + 0.5) * step
        gx, gy = np.meshgrid(axis, axis, indexing="ij")
        inside = gx ** 2 + gy ** 2 < r_cell ** 2
        solid = np.zeros((2 * n, 2 * n, len(zs)), dtype=bool)
        radius = 0.5 * diameter
        reach = int(np.ceil(radius / step)) + 1
        off = np.arange(-reach, reach + 1)
        ox, oy, oz = np.meshgrid(off, off, off, indexing="ij")
        ox, oy, oz = ox.ravel(), oy.ravel(), oz.ravel()
        for x, y, z in np.asarray(seeds, dtype=float).reshape(-1, 3):
            i = np.floor((x + n * step) / step).astype(int) + ox
            j = np.floor((y + n * step) / step).astype(int) + oy
            k = np.floor(z / step).astype(int) + oz
            ok = (i >= 0) & (i < 2 * n) & (j >= 0) & (j < 2 * n) & (k >= 0) & (k < len(zs))
            i, j, k = i[ok], j[ok], k[ok]
            near = (axis[i] - x) ** 2 + (axis[j] - y) ** 2 + (zs[k] - z) ** 2 < radius ** 2
            solid[i[near], j[near], k[near]] = True
        open_ = ~solid & inside[:, :, None]
        ii, jj, kk = np.nonzero(open_)
        # each open point's distance from the orifice (the floor's centre)
        self.distance = np.sqrt(axis[ii] ** 2 + axis[jj] ** 2 + zs[kk] ** 2)
        # and every point's in the cell below top, open or not (the room pores and seeds share)
        gi, gj = np.nonzero(inside)
        self.room = np.sort(np.sqrt((axis[gi] ** 2 + axis[gj] ** 2)[:, None] + zs[None, :] ** 2).ravel())
        self.cell = step ** 3
        self.top = top
        self.porosity = open_.sum() / max(inside.sum() * len(zs), 1)

    def pores_within(self, r):
        """Pore volume of the bed within distance r of the orifice."""
        return float(np.count_nonzero(self.distance < r)) * self.cell

    def room_within(self, r):
        """The cell's volume below top within distance r of the orifice, seeds included."""
        return float(np.searchsorted(self.room, r)) * self.cell

    def radius_holding(self, volume):
        """The distance from the orifice within which the bed's pores hold `volume`: where a
        saturated front would stand with that much liquid in the bed."""
        d = np.sort(self.distance)
        k = int(np.ceil(volume / self.cell))
        return float(d[min(max(k - 1, 0), len(d) - 1)]) if len(d) else 0.0


def saturation_front(grid, liquid, volumes, share=FRONT_SHARE, behind=BEHIND):
    """The wetted region around the orifice in one snapshot: liquid atoms at `liquid` (N x 3)
    carrying `volumes` (mass / rho_liquid). The front is the distance from the orifice within
    which `share` of the liquid in the bed lies; the saturation behind it is the liquid volume
    over the pore volume (grid) within front - `behind`. Also where that front would stand if
    the liquid filled the pores from the orifice out (grid.radius_holding of the same share):
    the two agree for a saturated dome about the orifice (a ball clipped by the cell; once
    the liquid stands as a level across the cell, surface_rise measures its rise). Liquid
    above the dry bed's top is not in the bed and not counted."""
    liquid = np.asarray(liquid, dtype=float).reshape(-1, 3)
    volumes = np.asarray(volumes, dtype=float)
    in_bed = liquid[:, 2] < grid.top
    r = np.sqrt((liquid[in_bed] ** 2).sum(axis=1))
    v = volumes[in_bed]
    out = {"front": 0.0, "saturation": None, "saturated_front": 0.0, "bed_liquid": float(v.sum())}
    if v.sum() <= 0.0:
        return out
    order = np.argsort(r)
    cum = np.cumsum(v[order])
    front = float(r[order][np.searchsorted(cum, share * cum[-1])])
    out["front"] = front
    out["saturated_front"] = grid.radius_holding(share * v.sum())
    inner = front - behind
    pores = grid.pores_within(inner)
    if inner > 0.0 and pores > 0.0:
        out["saturation"] = float(v[r < inner].sum() / pores)
    return out


def wetted_profile(grid, liquid, volumes, edges, before=None):
    """Where the liquid and the unfilled pores lie: per shell [edges[i], edges[i+1]) of distance
    from the orifice, the liquid over the pores there (saturation), the porosity, the porosity
    of the bed `before` (a PoreGrid of an earlier snapshot: where the seeds have left), and the
    pore volume the liquid leaves unfilled. Liquid above grid.top is not counted."""
    liquid = np.asarray(liquid, dtype=float).reshape(-1, 3)
    volumes = np.asarray(volumes, dtype=float)
    keep = liquid[:, 2] < grid.top
    r, v = np.sqrt((liquid[keep] ** 2).sum(axis=1)), volumes[keep]
    rows = []
    for a, b in zip(edges[:-1], edges[1:]):
        pores = grid.pores_within(b) - grid.pores_within(a)
        room = grid.room_within(b) - grid.room_within(a)
        held = float(v[(r >= a) & (r < b)].sum())
        row = {"inner": float(a), "outer": float(b), "saturation": held / pores if pores > 0 else None,
               "porosity": pores / room if room > 0 else None, "unfilled": pores - held}
        if before is not None:
            room0 = before.room_within(b) - before.room_within(a)
            row["porosity_before"] = (before.pores_within(b) - before.pores_within(a)) / room0 if room0 > 0 else None
        rows.append(row)
    return rows


def cavity_share(grid, before, liquid, volumes, share=FRONT_SHARE, behind=BEHIND):
    """How much of the wetted region's deficit is room the seeds have left. Behind the front of
    saturation_front (within front - behind) the pores left unfilled on this bed are
    pores - liquid; the seeds that have moved out of that region since `before` (a PoreGrid of
    an earlier bed) opened pores_now - pores_before of it. Their ratio is the cavity's share of
    the deficit: 0 where the seeds stayed, 1 where the liquid would just fill the earlier bed's
    pores (the deficit is then all cavity), above 1 where it would overfill them. Also the
    saturation counted both ways: on this bed's pores (the cavity counted as pores) and on
    the earlier bed's (as if the seeds had stayed)."""
    res = saturation_front(grid, liquid, volumes, share, behind)
    out = {"front": res["front"], "saturation": res["saturation"], "saturation_before": None, "deficit": None,
           "cavity_room": None, "cavity_share": None}
    inner = res["front"] - behind
    if res["saturation"] is None or inner <= 0.0:
        return out
    pores, pores0 = grid.pores_within(inner), before.pores_within(inner)
    held = res["saturation"] * pores
    out.update({"saturation_before": held / pores0 if pores0 > 0 else None, "deficit": pores - held,
                "cavity_room": pores - pores0,
                "cavity_share": (pores - pores0) / (pores - held) if pores > held else None})
    return out


def front_pace(times, fronts, saturated_fronts):
    """How fast the front advances against a saturated front holding the same liquid: the
    slope of the measured front's distance over the slope of the saturated front's, by least
    squares over the snapshots (1 for a saturated front; the level's Q/(A eps) once flat)."""
    t = np.asarray(times, dtype=float)
    if len(t) < 2:
        return None
    a = np.polyfit(t, np.asarray(fronts, dtype=float), 1)[0]
    b = np.polyfit(t, np.asarray(saturated_fronts, dtype=float), 1)[0]
    return float(a / b) if b > 0 else None


def injection_rows(workdir):
    """The injection's thermo rows from the log, each a list of floats: the rows after
    in.cell's "CELL: dry bed top" line under the header "Step t ...", up to its loop time."""
    lines = (Path(workdir) / "log.liggghts").read_text().splitlines()
    start = next(i for i, l in enumerate(lines) if l.startswith("CELL: dry bed top"))
    rows, on = [], False
    for l in lines[start:]:
        f = l.split()
        if f[:2] == ["Step", "t"]:
            on = True
        elif on:
            if l.startswith("Loop time"):
                break
            try:  # thermo rows; other lines (warnings, the fixes' notes) pass
                rows.append([float(x) for x in f])
            except ValueError:
                pass
    return [r for r in rows if len(r) >= 2]


def injection_clock(workdir):
    """The injection's thermo rows (step, time since the inlet opened) from the log."""
    rows = injection_rows(workdir)
    return np.array([int(r[0]) for r in rows]), np.array([r[1] for r in rows])


def clock_time(step, steps, times):
    """The time of `step` from the thermo rows (steps, times); past the last row (a log not
    yet flushed, a run stopped) at the last rows' pace."""
    if len(steps) >= 2 and step > steps[-1]:
        return float(times[-1] + (step - steps[-1]) * (times[-1] - times[-2]) / (steps[-1] - steps[-2]))
    return float(np.interp(step, steps, times))


def resume_time(workdir, step):
    """The injection's time at `step` of in.cell's run in `workdir`: in.cell's tresume for
    continuing that run from its restart file cell.dat.STEP.restart (restartevery)."""
    return clock_time(step, *injection_clock(workdir))


def clumped(points, within):
    """Whether each point has another within `within` (cell binning at that size: the
    neighbours of a point lie in its own or the 26 adjacent cells)."""
    points = np.asarray(points, dtype=float)
    n = len(points)
    near = np.zeros(n, dtype=bool)
    if n < 2:
        return near
    cells = np.floor(points / within).astype(np.int64)
    cells -= cells.min(axis=0)
    span = cells.max(axis=0) + 3
    key = lambda c: (c[:, 0] * span[1] + c[:, 1]) * span[2] + c[:, 2]
    order = np.argsort(key(cells + 1), kind="stable")
    sorted_keys = key(cells + 1)[order]
    for off in np.array(np.meshgrid([-1, 0, 1], [-1, 0, 1], [-1, 0, 1], indexing="ij")).reshape(3, -1).T:
        k = key(cells + 1 + off)
        lo, hi = np.searchsorted(sorted_keys, k, "left"), np.searchsorted(sorted_keys, k, "right")
        for i in np.nonzero(hi > lo)[0]:
            if near[i]:
                continue
            js = order[lo[i]:hi[i]]
            js = js[js != i]
            if len(js) and np.min(np.sum((points[js] - points[i]) ** 2, axis=1)) < within * within:
                near[i] = True
    return near


def clumping(dump, dx, within=0.1, orifice_reach=1.5e-3):
    """The clumping of the liquid in one of in.cell's snapshots: the share of liquid atoms that
    lie within `within` x dx of another, over all the liquid and within `orifice_reach` of
    the orifice (the floor's centre), and the counts (docs/validation.md, "Keeping floor
    liquid apart")."""
    step, cols = render_cell.read_dump(dump)
    wet = cols["type"] == 2
    pts = np.c_[cols["x"], cols["y"], cols["z"]][wet]
    near = clumped(pts, within * dx)
    at_orifice = np.sqrt(np.sum(pts ** 2, axis=1)) < orifice_reach
    return {"step": step, "liquid": int(len(pts)), "clumped": int(near.sum()),
            "share": float(near.mean()) if len(pts) else 0.0,
            "at_orifice": int(at_orifice.sum()),
            "share_at_orifice": float(near[at_orifice].mean()) if at_orifice.any() else 0.0}


def clumping_history(workdir, dx, **kw):
    """clumping() of each of in.cell's snapshots, with the injection's time."""
    dumps = sorted(Path(workdir).glob("cell.dat.*.dump"), key=lambda p: int(p.name.split(".")[2]))
    clock_steps, clock_t = injection_clock(workdir)
    return [{"t": clock_time(c["step"], clock_steps, clock_t), **c} for c in (clumping(d, dx, **kw) for d in dumps)]


def wetting_history(workdir, bed_top, grain=1.1e-3):
    """saturation_front of each of in.cell's snapshots (cell.dat.STEP.dump, with the atoms'
    mass), on the pores of the first snapshot's bed (the seeds barely move before they are
    immersed). Returns rows of t, front, saturation, saturated front and their ratio (1 for
    a saturated dome: the front stands where Q t/eps of pores puts it), and front_pace over
    the rows whose front is still inside the bed."""
    dumps = sorted(Path(workdir).glob("cell.dat.*.dump"), key=lambda p: int(p.name.split(".")[2]))
    clock_steps, clock_t = injection_clock(workdir)
    rows, grid = [], None
    for path in dumps:
        step, cols = render_cell.read_dump(path)
        if "mass" not in cols:
            return {"rows": [], "pace": None}
        seeds = cols["type"] == 1
        if grid is None:
            grid = PoreGrid(np.c_[cols["x"], cols["y"], cols["z"]][seeds], grain, bed_top)
        wet = cols["type"] == 2
        res = saturation_front(grid, np.c_[cols["x"], cols["y"], cols["z"]][wet], cols["mass"][wet] / RHO_LIQUID)
        rows.append({"t": clock_time(step, clock_steps, clock_t), **res,
                     "front_ratio": res["front"] / res["saturated_front"] if res["saturated_front"] > 0 else None})
    # the pace while the front is a dome inside the bed (once it meets the bed's top or the
    # side wall the liquid's distances stop measuring its advance; the level's rise does)
    reach = min(bed_top, R_CELL) - BEHIND
    wet_rows = [r for r in rows if r["saturation"] is not None and r["front"] < reach]
    pace = front_pace([r["t"] for r in wet_rows], [r["front"] for r in wet_rows],
                      [r["saturated_front"] for r in wet_rows]) if len(wet_rows) >= 2 else None
    return {"rows": rows, "pace": pace, "bed_porosity": None if grid is None else float(grid.porosity)}


def run(ranks=1, workdir=None, Q=100.0, mgrain=4.0, dx=5e-4, tinject=0.5, tsettle=0.25, ndump=10, substeps=0,
        sigma=0.0, angle=0.0, tension=0.0, relperm="no", unfilled="no", wetting=False, shifting="no",
        restartevery=0, retention=0, sweep="yes"):
    """One rate; `substeps`: DEM steps per fluid step (0: in.cell's choice, floor(dtf/dtg));
    `sigma` > 0: the pores' capillary suction with that surface tension and contact `angle`
    (degrees); `tension` > 0: the resolved free surface's tension (pair sphdem
    surface_tension, N/m); `relperm`: the drag of partly wetted seeds (no or irmay);
    `unfilled`: the liquid keeps its pores' unfilled share (fix sphdem/fluid, yes or no); `wetting`: the saturation behind the front and the front's pace
    from the snapshots (wetting_history); `shifting`: fix sphdem/fluid's (no or the parting
    distance); `restartevery`: in.cell's restart files every N steps (0: none; resume one
    with in.cell's `resume`); `retention` 1: the pores hold their liquid down to their entry
    pressure (fix sphdem/fluid `retention`, with sigma and angle); `sweep`: fix sphdem/inlet's."""
    wd, proc, wall = run_liggghts(SCRIPTS / "poppy_seed" / "in.cell",
                                  {"Q": Q, "mgrain": mgrain, "dx": dx, "tinject": tinject, "tsettle": tsettle,
                                   "ndump": ndump, "substeps": substeps, "sigma": sigma, "angle": angle,
                                   "tension": tension, "relperm": relperm, "unfilled": unfilled, "shifting": shifting,
                                   "restartevery": restartevery, "retention": retention, "sweep": sweep},
                                  ranks=ranks, workdir=workdir, timeout=7200)
    rec, bed_top = read_record(wd)
    t = rec["t"][-1]
    qt = Q * 1e-6 / 60 * t
    err = (rec["liquid_volume"][-1] + rec["removed_volume"][-1]) / qt - 1
    rise = surface_rise(rec, bed_top)
    wet = wetting_history(wd, bed_top) if wetting else {"rows": [], "pace": None}
    pictures = [str(render_cell.render(d)) for d in sorted(Path(wd).glob("cell.dat.*.dump"))]
    return {"case": "poppy-seed", "passed": bool(abs(err) <= TOLERANCE), "error": abs(err), "tolerance": TOLERANCE,
            "wall_s": round(wall, 2), "ranks": ranks, "resolution": dx, "resolution_meaning": "dx (m)",
            "flow_rate_ml_min": Q, "grain_mass_g": mgrain, "substeps": substeps_of(wd), "sigma": sigma,
            "angle": angle, "tension": tension, "relperm": relperm, "unfilled": unfilled, "retention": retention,
            "sweep": sweep, "wetting": wet["rows"], "front_pace": wet["pace"],
            "saturation_behind_front": wet["rows"][-1]["saturation"] if wet["rows"] else None,
            "cost": cost_split(wd),
            "t": float(t), "bed_top": bed_top,
            "injected_volume": float(rec["liquid_volume"][-1] + rec["removed_volume"][-1]), "q_t": qt,
            "seeds": int(rec["seeds"][-1]),
            "regime": classify(rec, bed_top, mgrain), "lifted_fraction": float(rec["lifted"].max()),
            "jet_height": float(rec["jet_height"][-1]), "rim_height": float(rec["rim_height"][-1]),
            "axis_level": float(rec["axis_level"][-1]), "rim_level": float(rec["rim_level"][-1]),
            "pore_volume": pore_volume(bed_top, mgrain),
            "rise_flat_from": rise["t_flat"], "rise_flat_span": rise["flat_span"], "rise_rate": rise["rate"],
            "rise_linearity_r2": rise["r2"], "rise_flatness": rise["flatness"], "pictures": pictures,
            "workdir": str(wd)}


def cost_split(workdir):
    """The injection run's cost: fix sphdem/fluid's printed split (SPH sums, grain coupling)
    and LIGGGHTS's loop time and its timing breakdown (Pair, Neigh, Comm, Outpt, Other), all
    from the log's last run, in seconds, and their shares of the loop."""
    import re
    text = (Path(workdir) / "log.liggghts").read_text()
    out = {}
    m = re.findall(r"Fix sphdem/fluid \(id \w+\): (\d+) steps, SPH sums ([0-9.]+) s, grain coupling ([0-9.]+) s", text)
    if m:
        out.update(steps=int(m[-1][0]), sph=float(m[-1][1]), coupling=float(m[-1][2]))
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on", text)
    if loops:
        out["loop"] = float(loops[-1])
    last = text.rfind("Loop time of")
    for name in ("Pair", "Neigh", "Comm", "Outpt", "Other"):
        t = re.search(rf"^{name}\s+time \(%\) = ([0-9.eE+-]+)", text[last:], re.M) if last >= 0 else None
        if t:
            out[name.lower()] = float(t.group(1))
    if {"loop", "sph", "coupling", "pair", "neigh", "comm"} <= set(out):
        # shares of the loop, as `make bench` splits the cell (validation/bench.py): the DEM
        # contacts are the pair time less the SPH sums (pair sphdem's share of it)
        loop = out["loop"]
        shares = {"sph": out["sph"] / loop, "coupling": out["coupling"] / loop,
                  "dem_contact": max(out["pair"] - out["sph"], 0.0) / loop, "neighbour": out["neigh"] / loop,
                  "comm": out["comm"] / loop}
        shares["rest"] = 1.0 - sum(shares.values())
        out["shares"] = {k: round(v, 3) for k, v in shares.items()}
    return out


# The sweep's resolution and the injection span of each rate (s). At dx = 0.7 mm a
# simulated second costs about half what it costs at 0.5 mm (2.7x fewer particles; the
# jet's speed, which fix sphdem/inlet keeps at 2.12 m/s at 100 ml/min, sets the step), and
# the whole sweep runs here in 40 min, two runs side by side (docs/validation.md). The low
# rates run until their level has been flat for a while: at 100 ml/min the axis and rim levels meet at 0.15 s and the liquid reaches the
# bed top at 0.23 s; at 50 ml/min they meet at 0.46 s. The jets break through within 25 ms
# (200 ml/min) and sooner above; `adapt` can end a span early.
SWEEP_SPANS = {50.0: 0.6, 100.0: 0.25, 200.0: 0.05, 400.0: 0.03, 600.0: 0.03}
SWEEP_DX = 7e-4


def flat_linear_rise(row):
    """The issue's rise at 100 ml/min and below: a flat phase over at least a tenth of the
    run's span (5 of in.cell's 50 records) whose level rises nearly linearly."""
    return (row["rise_flat_from"] is not None and row["rise_flat_span"] >= 0.1 * row["t"]
            and row["rise_linearity_r2"] is not None and row["rise_linearity_r2"] >= LINEAR_R2)


def sweep(ranks=1, rates=tuple(SWEEP_SPANS), tinject=None, workdir=None, plot=None, dx=SWEEP_DX, jobs=None, **kw):
    """The issue's sweep: the cut-off between bottom-up and jet must lie in (100, 200] ml/min,
    with a flat, nearly linear rise at 100 ml/min and below (flat_linear_rise).
    Each rate runs in its own folder under `workdir`, `jobs` runs at a time (default: as many
    as the machine's cores hold at `ranks` each), the longest spans first; `plot` names a PNG
    of the levels and the lifted fraction against time."""
    jobs = jobs or max(1, (os.cpu_count() or 1) // ranks)

    def span(q):
        return tinject or SWEEP_SPANS.get(q, 0.05)

    def one(q):
        wd = None if workdir is None else Path(workdir) / f"q{int(q)}"
        if wd is not None:
            wd.mkdir(parents=True, exist_ok=True)
        return run(ranks=ranks, Q=q, tinject=span(q), workdir=wd, dx=dx, **kw)

    start = time.time()
    order = sorted(rates, key=span, reverse=True)
    with ThreadPoolExecutor(max_workers=jobs) as pool:  # each run is its own process
        done = dict(zip(order, pool.map(one, order)))
    rows = [done[q] for q in rates]
    low = all(r["regime"] == "bottom-up" and flat_linear_rise(r) for r in rows if r["flow_rate_ml_min"] <= 100)
    high = all(r["regime"] == "jet" for r in rows if r["flow_rate_ml_min"] >= 200)
    if plot:
        plot_sweep(rows, plot)
    return {"case": "poppy-seed-sweep", "passed": bool(low and high and all(r["passed"] for r in rows)),
            "error": max(r["error"] for r in rows), "tolerance": TOLERANCE, "ranks": ranks, "jobs": jobs,
            "wall_s": round(time.time() - start, 2), "run_wall_s": round(sum(r["wall_s"] for r in rows), 2),
            "rows": rows}


def plot_sweep(rows, path):
    """Liquid levels on the axis and at the rim, and the lifted fraction, against time."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for r in rows:
        rec, bed_top = read_record(r["workdir"])
        q = r["flow_rate_ml_min"]
        line, = a.plot(rec["t"] * 1e3, rec["axis_level"] * 1e3, label=f"{q:g} ml/min: axis")
        a.plot(rec["t"] * 1e3, rec["rim_level"] * 1e3, "--", color=line.get_color(), label="rim")
        b.plot(rec["t"] * 1e3, rec["lifted"] * 100, color=line.get_color(), label=f"{q:g} ml/min ({r['regime']})")
    a.axhline(rows[0]["bed_top"] * 1e3, color="k", lw=0.8, ls=":")
    a.set_xlabel("t (ms)"), a.set_ylabel("liquid level (mm)"), a.legend(fontsize=7, ncol=2)
    a.set_title("axis (solid) and rim (dashed) levels; dotted: dry bed top")
    b.set_xlabel("t (ms)"), b.set_ylabel("seeds lifted above the bed (%)"), b.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_levels(records, path, bed_top=None):
    """The liquid's levels on the axis and at the rim, and its highest point on the axis,
    against time, from one or more of in.cell's records (cell.dat) drawn as one run.
    `records`: paths, or (path, t0) pairs for parts continued from a restart file, whose
    time starts again at 0 (LIGGGHTS's restart file does not keep it). `bed_top` (m): a
    dotted line at the dry bed's top. Returns the PNG's path and the joined times."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    parts = [(r, 0.0) if isinstance(r, (str, Path)) else r for r in records]
    data = []
    for k, (p, t0) in enumerate(parts):
        d = np.loadtxt(p, comments="#", ndmin=2)
        d[:, 0] += t0
        if k + 1 < len(parts):  # a part's records past the next one's restart are superseded
            d = d[d[:, 0] < parts[k + 1][1]]
        data.append(d)
    t = np.concatenate([d[:, 0] for d in data])
    col = {c: np.concatenate([d[:, k] for d in data]) for k, c in enumerate(COLUMNS)}
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(t, col["axis_level"] * 1e3, label="axis level")
    ax.plot(t, col["rim_level"] * 1e3, "--", label="rim level")
    ax.plot(t, col["jet_height"] * 1e3, ":", label="highest liquid on the axis")
    if bed_top:
        ax.axhline(bed_top * 1e3, color="k", lw=0.8, ls=":", label="dry bed top")
    ax.set_xlabel("t (s)"), ax.set_ylabel("height (mm)"), ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path, t


CASES = {"poppy-seed-quick": quick, "poppy-seed": run, "poppy-seed-sweep": sweep}
