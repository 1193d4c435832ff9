#!/usr/bin/env python3
"""Run one validation case and print, as the last line, one JSON object:
{"case", "passed", "error", "tolerance", "wall_s", "ranks", "resolution", ...}.

    validation/run.py sps [--coupling one-way|two-way] [--drag stokes|difelice]
                          [--resolution H_OVER_D] [--ranks N] [--hc HC_OVER_D] [--demo]
                          [--zperiodic] [--width M] [--depth M]
    (--zperiodic: the column periodic in z too, for falls longer than the column, e.g. air
    to 10 t_d: --rhof 1.18 --mu 1.86e-5 --zperiodic --resolution 6)
    sps, cpb, rti also take the fluid: [--rhof KG_M3] [--mu PA_S] [--csound M_S]
    (default water; e.g. water-glycerol --rhof 1150 --mu 8.9e-3 --csound 30 for sps;
    docs/validation.md, "Other fluids")
    validation/run.py lb-poiseuille | lb-couette | lb-taylor-green | lb-mass | lb-stability [--ranks N]
    validation/run.py lb-sedimentation [--full] [--ranks N]
    validation/run.py lb-mesh-pipe [--full] | lb-mesh-couette [--full] [--ranks N]
    validation/run.py mesh-hydrostatic | mesh-couette [--ranks N]
    validation/run.py sph-imbibition [--ranks N]
    validation/run.py sph-grain-wetting [--free] [--ranks N]
    validation/run.py sph-floating-grains [--ranks N]   (in.floating: grains poured onto a pool)
    validation/run.py ladd-drag-array [--full] | ladd-torque [--full] | ladd-settling [--full] | ladd-settling-periodic | ladd-momentum |
                      ladd-lubrication [--ranks N]
    validation/run.py cpb | cpb-slab | cpb-pack-wave [--resolution H_OVER_D] [--ranks N]
    validation/run.py rti [--resolution H_OVER_D] [--ranks N] [--tend S] [--width M] [--diffusion DELTA] | rti-fluid [--ranks N] | sph-suspension-shear [--ranks N]
    validation/run.py rti-linear [--seed solenoidal|divergent] [--reaction mean|local|residual] [--continuity liquid|mixture]
                      [--rhof --mu --csound] [--tend S] [--wy M] [--width M] [--ranks N]
                      (both: in.rti against the mixture's linear initial-value problem; rti in the record's
                      configuration, seed solenoidal, reaction residual, continuity mixture)
    validation/run.py poppy-seed-quick [--ranks N]
    validation/run.py sph-shear-wave | sph-poiseuille [--full] [--ranks N]
    validation/run.py sc-laplace [--full] | sc-contact-angle [--full] | sc-mass | sc-adsorption [--ranks N]
    validation/run.py sph-laplace [--full] | sph-droplet-oscillation | sph-contact-angle [--tension-model csf|cohesion] |
                      sph-capillary-rise [--full] [--ranks N] [--tension-model csf|cohesion]
    validation/run.py sc-crosscheck   (needs lbmpy: requirements-bench.txt)
    validation/run.py poppy-seed --flow-rate Q [--grain-mass G] [--tinject S] [--dx M] [--sigma N_PER_M] [--angle DEG]
                                [--tension N_PER_M] [--relperm no|irmay]
                                [--unfilled no|yes|kernel] [--shifting no|DISTANCE] [--retention] [--sweep yes|no]
                                [--restart-every N] [--wetting]
                                [--ndump N] [--workdir DIR] [--ranks N]
    validation/run.py poppy-seed-sweep [--grain-mass G] [--tinject S] [--dx M] [--ranks N]
                      [--jobs J] [--workdir DIR] [--plot PNG]
"""
import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import cpb  # noqa: E402
import floating_grains  # noqa: E402
import grain_wetting  # noqa: E402
import imbibition  # noqa: E402
import poppy_seed  # noqa: E402
import rti  # noqa: E402
import shanchen  # noqa: E402
import ladd  # noqa: E402
import lb  # noqa: E402
import lb_mesh  # noqa: E402
import lb_sedimentation  # noqa: E402
import sph_mesh  # noqa: E402
import sps  # noqa: E402
import surface_tension  # noqa: E402
import viscosity  # noqa: E402


def demo_report(res):
    t, v, exact = res.pop("_series")
    t_d, u_t = res["t_d"], sps.stokes_terminal_velocity(res["rhof"], res["mu"])
    print(f"Single-particle sedimentation in SPH fluid rho_f = {res['rhof']:g} kg/m3, mu = {res['mu']:g} Pa s "
          "(d = 100 um, rho_p = 2500 kg/m3)")
    print(f"  coupling {res['coupling']}, drag {res['drag']}, h/d = {res['resolution']}")
    print(f"  t_d = {t_d:.4e} s, u_t = {u_t:.4e} m/s")
    print("    t/t_d    v_grain (m/s)   exact (m/s)   rel. error")
    import numpy as np
    for k in (1, 2, 3, 5, 10):
        i = int(np.argmin(np.abs(t - k * t_d)))
        print(f"    {t[i]/t_d:5.2f}    {v[i]:.5e}    {exact[i]:.5e}    {abs(v[i]-exact[i])/exact[i]:.2%}")
    print(f"  largest error over [t_d, 10 t_d]: {res['error']:.2%} (tolerance {res['tolerance']:.0%})")
    print(f"  fluid speed at the grain at release: {res['residual_fluid_speed_over_ut']:.2%} of u_t")
    print(f"  hydrostatic pressure error: {res['hydrostatic_error']:.2%}")
    print(f"  wall time: {res['wall_s']:.1f} s on {res['ranks']} rank(s)")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(t / t_d, v / u_t, label="SPH-DEM")
        ax.plot(t / t_d, exact / u_t, "--", label="exact")
        ax.set_xlabel("t / t_d"); ax.set_ylabel("v / u_t"); ax.legend(); ax.grid(alpha=0.3)
        ax.set_title(f"SPS, {res['coupling']}, {res['drag']}, h/d = {res['resolution']}")
        out = Path.cwd() / "sps_velocity.png"
        fig.tight_layout(); fig.savefig(out, dpi=120)
        print(f"  plot: {out}")
    except ImportError:
        pass


def summary(res):
    """The JSON line: the result's numbers, without the records ("_" keys) it carries."""
    return {k: v for k, v in res.items() if not k.startswith("_")}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", choices=["sps"] + sorted(lb.CASES) + sorted(lb_mesh.CASES) + sorted(lb_sedimentation.CASES) + sorted(ladd.CASES)
                    + sorted(cpb.CASES) + sorted(poppy_seed.CASES) + sorted(rti.CASES) + sorted(viscosity.CASES)
                    + sorted(shanchen.CASES) + sorted(sph_mesh.CASES) + sorted(imbibition.CASES) + sorted(grain_wetting.CASES) + sorted(floating_grains.CASES)
                    + sorted(surface_tension.CASES))
    ap.add_argument("--free", action="store_true", help="sph-grain-wetting: the liquid free under gravity with its own "
                    "surface tension (one run per grain)")
    ap.add_argument("--full", action="store_true", help="ladd-drag-array, ladd-torque, ladd-settling, lb-sedimentation, "
                    "sph-shear-wave, sph-poiseuille: the full sets (slow)")
    ap.add_argument("--coupling", default="two-way", choices=["one-way", "two-way"])
    ap.add_argument("--drag", default="stokes", choices=["stokes", "difelice"])
    ap.add_argument("--resolution", type=float, default=2.0, help="h/d")
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--hc", type=float, default=None,
                    help="coupling width h_c in grain diameters (default: h_c = h)")
    ap.add_argument("--demo", action="store_true", help="print a table and write a PNG plot")
    ap.add_argument("--zperiodic", action="store_true",
                    help="sps: the column periodic in z too (in.sps zperiodic yes; the slip against the fluid's mean)")
    ap.add_argument("--width", type=float, default=None,
                    help="sps: the column's width, m (default 0.004); rti, rti-linear: the column's width along x, "
                         "the wavelength, m (default 4e-3)")
    ap.add_argument("--depth", type=float, default=None, help="sps: the liquid's depth (periodic: the height), m "
                    "(default 0.006)")
    ap.add_argument("--flow-rate", type=float, default=100.0, help="poppy-seed: inflow, ml/min")
    ap.add_argument("--grain-mass", type=float, default=4.0, help="poppy-seed: seeds, g")
    ap.add_argument("--tinject", type=float, default=None,
                    help="poppy-seed: injection time, s (default 0.5; the sweep: poppy_seed.SWEEP_SPANS)")
    ap.add_argument("--workdir", default=None, help="poppy-seed-sweep: a folder for the runs")
    ap.add_argument("--plot", default=None, help="poppy-seed-sweep: a PNG of levels and lifted fraction; "
                    "sc-laplace: a PNG of dp against 1/R")
    ap.add_argument("--jobs", type=int, default=None,
                    help="poppy-seed-sweep: runs side by side (default: the cores over --ranks)")
    ap.add_argument("--dx", type=float, default=None,
                    help="poppy-seed: fluid spacing, m (default 5e-4; the sweep: poppy_seed.SWEEP_DX)")
    ap.add_argument("--substeps", type=int, default=None,
                    help="sps, poppy-seed: DEM steps per fluid step (fix sphdem/fluid substeps; "
                         "sps default 1, poppy-seed default in.cell's floor(dtf/dtg))")
    ap.add_argument("--sigma", type=float, default=None,
                    help="poppy-seed: surface tension (N/m) of the pores' capillary suction (default off)")
    ap.add_argument("--angle", type=float, default=0.0,
                    help="poppy-seed: contact angle (degrees) on the seeds of the pores' suction (default 0)")
    ap.add_argument("--tension", type=float, default=0.0,
                    help="poppy-seed: resolved surface tension (N/m), pair sphdem surface_tension (default off)")
    ap.add_argument("--wetting", action="store_true",
                    help="poppy-seed: the saturation behind the front and the front's pace from the snapshots")
    ap.add_argument("--relperm", default="no", choices=["no", "irmay"],
                    help="poppy-seed: the drag of partly wetted seeds (fix sphdem/couple relative_permeability)")
    ap.add_argument("--unfilled", default="no", choices=["no", "yes", "kernel"],
                    help="poppy-seed: the liquid keeps its pores' unfilled share (fix sphdem/fluid unfilled)")
    ap.add_argument("--shifting", default="no",
                    help="poppy-seed: fix sphdem/fluid shifting, no or the parting distance (default no)")
    ap.add_argument("--retention", action="store_true",
                    help="poppy-seed: the pores hold their liquid down to their entry pressure (fix sphdem/fluid "
                         "retention, with --sigma and --angle)")
    ap.add_argument("--sweep", default="yes", choices=["yes", "no"],
                    help="poppy-seed: fix sphdem/inlet sweep (default yes)")
    ap.add_argument("--restart-every", type=int, default=0,
                    help="poppy-seed: in.cell's restart files every N steps of the injection (default 0: none)")
    ap.add_argument("--ndump", type=int, default=10, help="poppy-seed: snapshots during the injection (default 10)")
    ap.add_argument("--rhof", type=float, default=None, help="sps, cpb, rti: the fluid's density, kg/m3 (default water)")
    ap.add_argument("--mu", type=float, default=None, help="sps, cpb, rti: the fluid's viscosity, Pa s (default water)")
    ap.add_argument("--csound", type=float, default=None,
                    help="sps, cpb, rti: the numerical sound speed, m/s (the scripts' defaults: 3, 3, 1.5); a viscous "
                         "liquid's short t_d needs a faster one (the step resolves t_d/25)")
    ap.add_argument("--tend", type=float, default=None, help="rti: simulated span, s (default 0.06)")
    ap.add_argument("--diffusion", type=float, default=None, help="rti, rti-fluid: pair_style sphdem diffusion DELTA")
    ap.add_argument("--seed", default=None, choices=list(rti.SEEDS),
                    help="rti, rti-linear: in.rti's seed (default solenoidal, the inviscid eigenmode; divergent, "
                         "in.rti's own default, has no mixture reference in water)")
    ap.add_argument("--wy", type=float, default=None, help="rti, rti-linear: the column's width along y, m (default 1e-3)")
    ap.add_argument("--reaction", default=None, choices=["local", "mean", "residual"],
                    help="rti, rti-linear: fix sphdem/couple reaction (default: rti's record's, rti.RECORD; local "
                         "adds the coupling's viscosity, residual brakes the particle-scale motion without it)")
    ap.add_argument("--continuity", default=None, choices=["liquid", "mixture"],
                    help="rti, rti-linear: fix sphdem/fluid continuity (default mixture)")
    ap.add_argument("--tension-model", default="csf", choices=["csf", "cohesion"],
                    help="sph-contact-angle, sph-capillary-rise: pair sphdem tension_model (default csf)")
    args = ap.parse_args()
    # the fluid and the other script options that sps, cpb and rti share
    fluid = {k: v for k, v in (("rhof", args.rhof), ("mu", args.mu), ("csound", args.csound)) if v is not None}
    rti_extra = {k: v for k, v in (("tend", args.tend), ("diffusion", args.diffusion), ("seed", args.seed),
                                   ("reaction", args.reaction), ("wy", args.wy), ("continuity", args.continuity),
                                   ("width", args.width)) if v is not None}
    # each module's cases, with the options they take
    for module, options in ((ladd, lambda c: {"full": args.full} if c in ("ladd-drag-array", "ladd-torque", "ladd-settling") else {}),
                            (poppy_seed, lambda c: {} if c == "poppy-seed-quick" else dict(
                                {"mgrain": args.grain_mass,
                                 "tinject": args.tinject if args.tinject or c == "poppy-seed-sweep" else 0.5},
                                **({"dx": args.dx} if args.dx else {}),
                                **({"workdir": args.workdir, "plot": args.plot, "jobs": args.jobs} if c == "poppy-seed-sweep" else {}),
                                **({"Q": args.flow_rate} if c == "poppy-seed" else {}),
                                **({"substeps": args.substeps} if c == "poppy-seed" and args.substeps else {}),
                                **({"sigma": args.sigma} if c == "poppy-seed" and args.sigma else {}),
                                **({"angle": args.angle, "tension": args.tension, "wetting": args.wetting,
                                    "relperm": args.relperm, "unfilled": args.unfilled, "shifting": args.shifting,
                                    "restartevery": args.restart_every, "retention": int(args.retention),
                                    "sweep": args.sweep,
                                    "ndump": args.ndump, "workdir": args.workdir} if c == "poppy-seed" else {}))),
                            (cpb, lambda c: dict({"hd": args.resolution}, **(fluid if c == "cpb" else {}))),
                            (rti, lambda c: {} if c == "sph-suspension-shear" else
                             ({"diffusion": args.diffusion} if args.diffusion is not None else {})
                             if c == "rti-fluid" else dict({"hd": args.resolution}, **fluid, **rti_extra)),
                            (viscosity, lambda c: {"full": args.full}),
                            (lb_sedimentation, lambda c: {"full": args.full}),
                            (shanchen, lambda c: {"full": args.full} if c in ("sc-laplace", "sc-contact-angle") else {}),
                            (lb_mesh, lambda c: {"full": args.full}),
                            (sph_mesh, lambda c: {}),
                            (imbibition, lambda c: {}),
                            (grain_wetting, lambda c: {"free": args.free}),
                            (floating_grains, lambda c: {}),
                            (surface_tension, lambda c: dict({"full": args.full}, **(
                                {"model": args.tension_model} if c in ("sph-contact-angle", "sph-capillary-rise") else {}))),
                            (lb, lambda c: {})):
        if args.case in module.CASES:
            res = module.CASES[args.case](ranks=args.ranks, **options(args.case))
            if args.case == "sc-laplace" and args.plot:
                shanchen.plot_laplace(res, args.plot)
            print(json.dumps(summary(res)))
            return 0 if res["passed"] else 1
    hcfactor = 1.0 if args.hc is None else args.hc / args.resolution
    column = {k: v for k, v in (("width", args.width), ("depth", args.depth)) if v is not None}
    res = sps.run(args.coupling, args.drag, args.resolution, args.ranks, hcfactor=hcfactor,
                  substeps=args.substeps or 1, zperiodic=args.zperiodic, **fluid, **column)
    if args.demo:
        demo_report(res)
    print(json.dumps(summary(res)))
    return 0 if res["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
