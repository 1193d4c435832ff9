#!/usr/bin/env python3
"""make bench: our figures against a peer measured in the same run, one JSON line each.

- SPH: pair sphdem + fix sphdem/fluid against LIGGGHTS's own SPH styles (sph/artVisc/tensCorr,
  sph/density/continuity, sph/pressure, as in its sph_1 tutorial) on the same periodic box,
  particle count and neighbour count; particle-steps per second.
- LB: fix lbm/fluid's pure stream-collide step on a periodic 128^3 box (MLUPS, 1 and 2 ranks)
  against lbmpy's generated D3Q19 SRT kernel (fzyx layout, 1 and 2 threads), with the
  fraction of the memory-bandwidth roofline from a STREAM-type copy measured in the same run.
- Resolved grains: the LB step with coupled grains (fix lbm/couple/ladd) against the same box
  without coupling, at solid fractions 5, 10 and 20%.
- Poppy-seed cell at the CI resolution (poppy-seed-quick): particle-steps per second of the
  wet cell against the dry DEM settle of the same run, and the split of the wet steps into
  SPH sums, grain coupling, DEM contact (LIGGGHTS's pair time less the SPH sums),
  neighbour lists, communication and the rest; and the gain of separate fluid and DEM steps
  (in.cell's `substeps`, measured in the same run as simulated time per wall second, beside
  the bound that the split and the two time-step limits allow).
- SPH pressure forms: pair sphdem's `pressure difference` (corrected difference form) against
  its default sum form on the same periodic box (what the RTI scenes pay for it).
- Shan-Chen components (`--only sc`): two components against one on the same periodic box
  (input_scripts/bench/in.sc_box; MLUPS count node updates of all components), against
  lbmpy's two-component Shan-Chen step built from its generated kernels
  (validation/lbmpy_shanchen.py, same box, G, tau and psi, one thread), and the share of the
  step that 28 resolved grains at the droplet's interface take with wetting, beside the same
  grains in one fluid.

Medians of several alternating runs: this machine is shared and noisy."""
import argparse
import json
import os
import re
import resource
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import SCRIPTS, run_liggghts  # noqa: E402

LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
NEIGH = re.compile(r"Ave neighs/atom = ([0-9.eE+-]+)")


def child_cpu_seconds():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def throughput(script, variables, cpu=None):
    """Particle-steps per wall second of the run's loop; with `cpu` (a list), the run's
    process CPU seconds (its setup included) appended to it."""
    cpu0 = child_cpu_seconds()
    _, proc, _ = run_liggghts(script, variables, timeout=1800)
    if cpu is not None:
        cpu.append(child_cpu_seconds() - cpu0)
    loops = LOOP.findall(proc.stdout)
    t, _, steps, atoms = loops[-1]
    neigh = NEIGH.findall(proc.stdout)
    return int(atoms) * int(steps) / float(t), int(atoms), float(neigh[-1]) if neigh else None


def alternating_medians(ours_args, peer_args, repeat, cpu=None):
    """throughput() of two runs, alternated `repeat` times (the machine's load drifts):
    the medians, each run's figures and the particle count and neighbour counts; with `cpu`
    (a dict), each run's process CPU seconds under 'ours' and 'peer'."""
    ours, peer = [], []
    for _ in range(repeat):
        o, atoms, n_o = throughput(*ours_args, cpu=None if cpu is None else cpu.setdefault("ours", []))
        p, _, n_p = throughput(*peer_args, cpu=None if cpu is None else cpu.setdefault("peer", []))
        ours.append(o)
        peer.append(p)
    return statistics.median(ours), statistics.median(peer), ours, peer, atoms, (n_o, n_p)


MLUPS = re.compile(r"Fix lbm/fluid \(id \w+\): \d+ LB steps on .* nodes, ([0-9.]+) MLUPS .*, ([0-9.]+) bytes per node")
GRAIN_SHARE = re.compile(r"grain coupling [0-9.]+ s, ([0-9.]+)% on top")


def lb_mlups(n, steps, ranks, collision="bgk"):
    _, proc, _ = run_liggghts(SCRIPTS / "bench" / "in.lb_box", {"n": n, "steps": steps, "collision": collision},
                              ranks=ranks, timeout=1800)
    m = MLUPS.search(proc.stdout)
    return float(m.group(1)), float(m.group(2))


def lb_bench(n, steps, repeat):
    import subprocess
    peer_cmd = [sys.executable, str(Path(__file__).parent / "lbmpy_peer.py"), "--n", str(n), "--steps", str(steps),
                "--repeat", "1"]
    ours1, ours2, peer = [], [], []
    bytes_node = None
    for _ in range(repeat):
        m1, bytes_node = lb_mlups(n, steps, 1)
        m2, _ = lb_mlups(n, steps, 2)
        ours1.append(m1)
        ours2.append(m2)
        out = subprocess.run(peer_cmd, capture_output=True, text=True, timeout=1800)
        if out.returncode != 0:
            print(json.dumps({"bench": "lb_periodic_box", "error": "lbmpy peer failed: install requirements-bench.txt",
                              "detail": out.stderr[-500:]}))
            return
        peer.append(json.loads(out.stdout.strip().splitlines()[-1]))
    med = statistics.median
    p1 = med([p["mlups_1thread"] for p in peer])
    p2 = med([p["mlups_2threads"] for p in peer if p["mlups_2threads"]] or [float("nan")])
    bw1 = med([p["stream_copy_gbs_1thread"] for p in peer])
    bw2 = med([p["stream_copy_gbs_2threads"] for p in peer])
    o1, o2 = med(ours1), med(ours2)
    # roofline: a D3Q19 update moves 19 x 8 x 2 = 304 bytes counted like a STREAM copy
    roof1, roof2 = bw1 * 1e3 / 304, bw2 * 1e3 / 304
    print(json.dumps({
        "bench": "lb_periodic_box_bgk", "unit": "MLUPS", "nodes": f"{n}^3",
        "ours_1rank": round(o1, 2), "peer_1thread": round(p1, 2), "ratio_1": round(o1 / p1, 3),
        "ours_2ranks": round(o2, 2), "peer_2threads": round(p2, 2), "ratio_2": round(o2 / p2, 3),
        "stream_copy_gbs": {"1": round(bw1, 2), "2": round(bw2, 2)},
        "roofline_fraction": {"1": round(o1 / roof1, 3), "2": round(o2 / roof2, 3)},
        "bytes_per_node": bytes_node, "peer": f"lbmpy {peer[0]['lbmpy_version']} SRT fzyx",
        "runs": repeat, "ours_all": {"1": ours1, "2": ours2},
    }), flush=True)


def ladd_overhead(repeat, steps=200, n=72):
    """Cost of resolved grains: LB step time with coupled grains over the same box without
    coupling. One box size for all solid fractions (5, 9, 16, 25%: k^3 grains of radius 4 on a
    cubic lattice of spacing n/k), so that cache effects do not differ between them. Also the
    grains' share timed inside the coupled run itself (fix lbm/fluid's 'grain coupling' line),
    which a busy machine disturbs far less than two separate runs."""
    for k in (4, 5, 6, 7):
        s = n / k
        pure, coupled, in_run = [], [], []
        for _ in range(repeat):
            for couple, out in ((0, pure), (1, coupled)):
                _, proc, _ = run_liggghts(SCRIPTS / "bench" / "in.ladd_box",
                                          {"n": n, "s": s, "couple": couple, "steps": steps}, timeout=1800)
                out.append(float(MLUPS.search(proc.stdout).group(1)))
                if couple:
                    in_run.append(float(GRAIN_SHARE.search(proc.stdout).group(1)) / 100)
        mp, mc = statistics.median(pure), statistics.median(coupled)
        phi = 4 / 3 * 3.14159265 * 64 / s ** 3
        print(json.dumps({"bench": f"ladd_overhead_phi_{phi:.2f}", "unit": "MLUPS", "nodes": f"{n}^3",
                          "grains": k ** 3, "solid_fraction": round(phi, 3),
                          "ours_coupled": round(mc, 2), "peer_pure_fluid": round(mp, 2),
                          "overhead": round(mp / mc - 1, 3), "overhead_in_run": round(statistics.median(in_run), 3),
                          "goal_overhead_at_10pct": 0.25, "runs": repeat}),
              flush=True)


PAIR = re.compile(r"^Pair\s+time \(%\) = ([0-9.eE+-]+)", re.M)
NEIGH_T = re.compile(r"^Neigh\s+time \(%\) = ([0-9.eE+-]+)", re.M)
COMM_T = re.compile(r"^Comm\s+time \(%\) = ([0-9.eE+-]+)", re.M)
SPH_SPLIT = re.compile(r"Fix sphdem/fluid \(id \w+\): (\d+) steps, SPH sums ([0-9.]+) s, grain coupling ([0-9.]+) s")


def wet_loop(Q, substeps):
    """One CI-span cell: its output, its loop records (dry settle, then wet), the substeps
    in.cell chose and the wet run's simulated ms per wall s."""
    _, proc, _ = run_liggghts(SCRIPTS / "poppy_seed" / "in.cell",
                              {"Q": Q, "mgrain": 0.5, "tsettle": 0.1, "tinject": 0.02, "substeps": substeps},
                              timeout=1800)
    loops = LOOP.findall(proc.stdout)
    t_wet, _, steps, _ = loops[-1]
    n_sub = int(re.search(r"fluid steps of (\d+) DEM steps", proc.stdout).group(1))
    return proc.stdout, loops, n_sub, int(steps) * cell_dt(Q, n_sub) * 1e3 / float(t_wet)


def cell_bench(repeat, Q=100.0, Q_separate=50.0):
    """The poppy-seed cell of poppy-seed-quick: its wet steps against its own dry settle (one step
    for fluid and DEM); and, at Q_separate, in.cell's separate steps (substeps 0: floor(dtf/dtg))
    against one step, alternating, as simulated time per wall second."""
    rows, separate = [], []
    for _ in range(repeat):
        out, loops, _, _ = wet_loop(Q, 1)
        _, _, _, one = wet_loop(Q_separate, 1)
        _, _, n_sub, sep = wet_loop(Q_separate, 0)
        separate.append({"substeps": n_sub, "gain": sep / one})
        t_dry, _, steps_dry, atoms_dry = loops[-2]
        t_wet, _, steps_wet, atoms_wet = loops[-1]
        pair = float(PAIR.findall(out)[-1])
        neigh = float(NEIGH_T.findall(out)[-1])
        comm = float(COMM_T.findall(out)[-1])
        _, sph, cpl = SPH_SPLIT.findall(out)[-1]
        t_wet, sph, cpl = float(t_wet), float(sph), float(cpl)
        rows.append({"wet": int(atoms_wet) * int(steps_wet) / t_wet, "dry": int(atoms_dry) * int(steps_dry) / float(t_dry),
                     "step_wet": t_wet / int(steps_wet), "step_dry": float(t_dry) / int(steps_dry),
                     "sph": sph / t_wet, "coupling": cpl / t_wet, "dem_contact": max(pair - sph, 0.0) / t_wet,
                     "neighbour": neigh / t_wet, "comm": comm / t_wet, "atoms": int(atoms_wet)})
    med = {k: statistics.median(r[k] for r in rows) for k in rows[0]}
    med["rest"] = 1.0 - med["sph"] - med["coupling"] - med["dem_contact"] - med["neighbour"] - med["comm"]
    dt_fluid, dt_dem = cell_limits(Q)
    # what separate steps could gain at best: the fluid part (SPH, coupling) at its own limit,
    # the rest at the DEM's (N need not be whole)
    fluid_share = med["sph"] + med["coupling"]
    dt = min(dt_fluid, dt_dem)
    gain = 1.0 / (fluid_share * dt / dt_fluid + (1 - fluid_share) * dt / dt_dem)
    print(json.dumps({"bench": "poppy_seed_cell_quick", "unit": "particle-steps/s", "flow_rate_ml_min": Q,
                      "atoms_wet": med["atoms"], "ours_wet": round(med["wet"]), "peer_dry_dem_same_run": round(med["dry"]),
                      "seconds_per_step_wet": round(med["step_wet"], 5), "seconds_per_step_dry": round(med["step_dry"], 6),
                      "split": {k: round(med[k], 3) for k in ("sph", "coupling", "dem_contact", "neighbour", "comm", "rest")},
                      "dt_fluid_limit": dt_fluid, "dt_dem_limit": dt_dem,
                      "separate_steps_gain_bound": round(gain, 3),
                      "separate_steps": {"flow_rate_ml_min": Q_separate, "substeps": separate[0]["substeps"],
                                         "gain_measured": round(statistics.median(r["gain"] for r in separate), 3)},
                      "runs": repeat}), flush=True)


def cell_limits(Q):
    """The two time-step limits of in.cell: fluid 0.3 h/c with c = 10 u_in; DEM 0.2 t_Rayleigh."""
    dx, dg, rhog, E, nu = 5e-4, 1.1e-3, 1160.0, 5e6, 0.3
    u_in = Q * 1e-6 / 60 / (4 * dx * dx)
    dt_fluid = 0.3 * 1.5 * dx / (10 * u_in)
    t_rayleigh = 3.14159265 * 0.5 * dg * (rhog * 2 * (1 + nu) / E) ** 0.5 / (0.1631 * nu + 0.8766)
    return dt_fluid, 0.2 * t_rayleigh


def cell_dt(Q, substeps):
    """in.cell's timestep: min(dtf/N, dtg)."""
    dt_fluid, dt_dem = cell_limits(Q)
    return min(dt_fluid / substeps, dt_dem)


def sc_mlups(n, steps, comps, grains=0):
    _, proc, _ = run_liggghts(SCRIPTS / "bench" / "in.sc_box", {"n": n, "steps": steps, "comps": comps,
                                                               "grains": grains}, timeout=1800)
    m = MLUPS.search(proc.stdout)
    share = GRAIN_SHARE.search(proc.stdout)
    return float(m.group(1)), float(m.group(2)), float(share.group(1)) if share else None


def sc_bench(repeat, n=64, steps=50):
    one, two, peer, shares1, shares2 = [], [], [], [], []
    peer_error = None
    for _ in range(repeat):
        one.append(sc_mlups(n, steps, 1)[0])
        m2, bytes2, _ = sc_mlups(n, steps, 2)
        two.append(m2)
        try:
            import lbmpy_shanchen
            peer.append(lbmpy_shanchen.kernel_mlups(n=n, steps=steps, repeat=1, G=6.0,
                                                    reference=False)["mlups_two_component"])
        except Exception as e:  # lbmpy missing or failing: report ours alone
            peer_error = str(e)[:200]
        shares1.append(sc_mlups(n, steps, 1, grains=1)[2])
        shares2.append(sc_mlups(n, steps, 2, grains=1)[2])
    m1, m2 = statistics.median(one), statistics.median(two)
    print(json.dumps({"bench": "sc_two_vs_one_component", "unit": "MLUPS", "nodes": f"{n}^3", "ours": m2,
                      "peer": m1, "ratio": round(m2 / m1, 3), "goal": 0.45, "bytes_per_node": bytes2,
                      "our_style": "lbm/fluid, 2 components, shanchen G 6, BGK",
                      "peer_style": "lbm/fluid, one component, BGK (fused kernel)", "runs": repeat,
                      "ours_all": two, "peer_all": one}), flush=True)
    if peer:
        mp = statistics.median(peer)
        print(json.dumps({"bench": "sc_two_components_vs_lbmpy", "unit": "MLUPS", "nodes": f"{n}^3", "ours": m2,
                          "peer": mp, "ratio": round(m2 / mp, 3), "goal": 1.0, "threads": 1,
                          "peer_style": "lbmpy 2.0 Shan-Chen two components (validation/lbmpy_shanchen.py)",
                          "runs": repeat, "ours_all": two, "peer_all": peer}), flush=True)
    else:
        print(json.dumps({"bench": "sc_two_components_vs_lbmpy", "error": peer_error}), flush=True)
    print(json.dumps({"bench": "sc_grain_share_with_wetting", "unit": "% of the fluid step", "grains": 28,
                      "ours": statistics.median(shares2), "peer": statistics.median(shares1),
                      "ratio": round(statistics.median(shares2) / statistics.median(shares1), 3),
                      "our_style": "2 components, wetting A 0.1", "peer_style": "the same grains in one fluid",
                      "runs": repeat, "ours_all": shares2, "peer_all": shares1}), flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=30, help="particles per box side")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--lb-n", type=int, default=128, help="lattice nodes per box side")
    ap.add_argument("--lb-steps", type=int, default=50)
    ap.add_argument("--only", choices=["sph", "lb", "ladd", "cell", "sc"], default=None)
    args = ap.parse_args()
    if args.only in (None, "lb"):
        lb_bench(args.lb_n, args.lb_steps, args.repeat)
    if args.only in (None, "ladd"):
        ladd_overhead(args.repeat)
    if args.only in (None, "cell"):
        cell_bench(args.repeat)
    if args.only in (None, "sc"):
        sc_bench(args.repeat)
    if args.only in ("lb", "ladd", "cell", "sc"):
        return
    common = {"n": args.n, "steps": args.steps}
    bench = SCRIPTS / "bench"
    for kernel in ("wendland", "cubicspline"):
        cpu = {}
        mo, mp, ours, peer, atoms, (n_o, n_p) = alternating_medians(
            (bench / "in.box_sphdem", dict(common, kernel=kernel)), (bench / "in.box_liggghts_sph", common),
            args.repeat, cpu)
        cpu_ours, cpu_peer = statistics.median(cpu["ours"]), statistics.median(cpu["peer"])
        print(json.dumps({
            "bench": f"sph_periodic_box_{kernel}", "unit": "particle-steps/s", "particles": atoms,
            "ours": round(mo), "peer": round(mp), "ratio": round(mo / mp, 3),
            # process CPU seconds of each whole run (setup included), a second figure on a
            # shared machine, where the wall time counts the other jobs' share too
            "cpu_s": {"ours": round(cpu_ours, 2), "peer": round(cpu_peer, 2)},
            "ratio_cpu": round(cpu_peer / cpu_ours, 3), "load_average": round(os.getloadavg()[0], 1),
            "peer_style": "LIGGGHTS sph/artVisc/tensCorr cubicspline + sph/density/continuity + sph/pressure",
            "our_style": f"sphdem kernel {kernel} viscosity artificial 0.1 pressure sum (variable h, Omega, porosity EOS) + sphdem/fluid",
            "neighbours_per_atom": {"ours": n_o, "peer": n_p}, "runs": args.repeat,
            "ours_all": [round(x) for x in ours], "peer_all": [round(x) for x in peer],
        }), flush=True)
    md, ms, diff, summ, atoms, _ = alternating_medians(
        (bench / "in.box_sphdem", dict(common, kernel="wendland", pressure="difference")),
        (bench / "in.box_sphdem", dict(common, kernel="wendland", pressure="sum")), args.repeat)
    print(json.dumps({
        "bench": "sph_pressure_difference_vs_sum", "unit": "particle-steps/s", "particles": atoms,
        "ours": round(md), "peer": round(ms), "ratio": round(md / ms, 3),
        "peer_style": "sphdem kernel wendland pressure sum (default)",
        "our_style": "sphdem kernel wendland pressure difference", "runs": args.repeat,
        "ours_all": [round(x) for x in diff], "peer_all": [round(x) for x in summ],
    }), flush=True)


if __name__ == "__main__":
    main()
