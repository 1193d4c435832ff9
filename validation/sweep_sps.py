#!/usr/bin/env python3
"""Speed against error for single-particle sedimentation: h/d = 6, 3, 2, 1.5, one-way and
two-way coupling, Stokes drag. Writes docs/validation_sps.json, the table in
docs/validation.md (between the SPS-TABLE markers) and docs/sps_error_vs_cost.png, and
checks each row against what docs/validation.md says of it ("What the numbers say"); exits
non-zero when a claim fails. `--quick`: only h/d = 6 and 3 (a minute), nothing rewritten.

Claims (tolerances):
- every row: the hydrostatic column within 1% of rho g depth, the fluid at the grain at
  release below 0.1% of u_t;
- one-way: v(10 t_d)/exact - 1 is the porosity error of the grain's own smeared volume,
  0.150 (pi/6) (d/h)^3 (0.98% at h/d = 2), within 0.15 points; max error within 1% for h/d >= 2;
- two-way, h_c = h: within 1% at h/d = 6 (the paper's resolution); the grain fast (v(10 t_d)
  above exact) by 2.5%, 6.6%, 10.2% at h/d = 3, 2, 1.5, within 0.5, 1 and 1.5 points, growing
  as h_c shrinks;
- two-way, h_c = max(h, 5d): max error within 1% at every h/d.
"""
import argparse
import json
import math
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sps  # noqa: E402

DOCS = Path(__file__).resolve().parent.parent / "docs"


TWO_WAY_FAST = {3.0: (0.0251, 0.005), 2.0: (0.0661, 0.01), 1.5: (0.1017, 0.015)}  # (table, tolerance)


def claims(rows):
    """The failed claims of the module docstring, as lines (empty: all hold)."""
    bad = []
    for r in rows:
        hd, err, slip = r["resolution"], r["error"], r["v_end"] / r["v_exact_end"] - 1
        name = f"{r['series']}, h/d = {hd:g}"
        if r["hydrostatic_error"] > 0.01:
            bad.append(f"{name}: hydrostatic error {r['hydrostatic_error']:.2%} above 1%")
        if r["residual_fluid_speed_over_ut"] > 1e-3:
            bad.append(f"{name}: fluid speed at release {r['residual_fluid_speed_over_ut']:.3%} of u_t, above 0.1%")
        if r["series"].startswith("one-way"):
            want = 0.150 * math.pi / 6 / hd ** 3
            if abs(slip - want) > 0.0015:
                bad.append(f"{name}: v(10 t_d)/exact - 1 = {slip:+.2%}, the porosity error {want:+.2%} +- 0.15 points")
            if hd >= 2 and err > 0.01:
                bad.append(f"{name}: max error {err:.2%} above 1%")
        elif r["series"] == "two-way, h_c = h":
            if hd >= 6 and err > 0.01:
                bad.append(f"{name}: max error {err:.2%} above 1%")
            if hd in TWO_WAY_FAST:
                want, tol = TWO_WAY_FAST[hd]
                if abs(slip - want) > tol:
                    bad.append(f"{name}: v(10 t_d)/exact - 1 = {slip:+.2%}, documented {want:+.2%} +- {tol:.1%}")
        elif err > 0.01:
            bad.append(f"{name}: max error {err:.2%} above 1%")
    fast = [r for r in rows if r["series"] == "two-way, h_c = h"]
    fast.sort(key=lambda r: -r["resolution"])
    errs = [r["error"] for r in fast]
    if any(b <= a for a, b in zip(errs, errs[1:])):
        bad.append(f"two-way, h_c = h: the error does not grow as h_c shrinks: {errs}")
    return bad


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="h/d = 6 and 3 only; check, rewrite nothing")
    args = ap.parse_args()
    rows = []
    # (coupling, h_c rule): the paper's h_c = h, and h_c = 5 d, wide enough that the
    # grain's own reaction does not drag the fluid at the grain (docs/validation.md)
    for coupling, hc_rule in (("one-way", "h"), ("two-way", "h"), ("two-way", "5d")):
        for hd in ((6.0, 3.0) if args.quick else (6.0, 3.0, 2.0, 1.5)):
            hcfactor = 1.0 if hc_rule == "h" else max(1.0, 5.0 / hd)
            res = sps.run(coupling, "stokes", hd, hcfactor=hcfactor)
            res.pop("_series")
            res.pop("workdir")
            res["series"] = f"{coupling}, h_c = {'h' if hc_rule == 'h' else 'max(h, 5d)'}"
            rows.append(res)
            print(json.dumps(res), flush=True)
    bad = claims(rows)
    for line in bad:
        print("FAILED:", line, flush=True)
    print(json.dumps({"case": "sps-sweep", "passed": not bad, "rows": len(rows), "failed": bad}), flush=True)
    if args.quick:
        return 1 if bad else 0
    (DOCS / "validation_sps.json").write_text(json.dumps(rows, indent=1))
    table = ["| coupling | h_c/d | h/d | max error [t_d, 10 t_d] | v(10 t_d)/exact - 1 | fluid speed at grain at release / u_t | hydrostatic error | wall time (s) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        table.append(f"| {r['coupling']} | {r['hc_over_h'] * r['resolution']:g} | {r['resolution']:g} | {r['error']:.2%} | {r['v_end']/r['v_exact_end']-1:+.2%} | "
                     f"{r['residual_fluid_speed_over_ut']:.3%} | {r['hydrostatic_error']:.2%} | {r['wall_s']:.1f} |")
    md = DOCS / "validation.md"
    text = md.read_text()
    text = re.sub(r"<!-- SPS-TABLE -->.*<!-- /SPS-TABLE -->",
                  "<!-- SPS-TABLE -->\n" + "\n".join(table) + "\n<!-- /SPS-TABLE -->", text, flags=re.S)
    md.write_text(text)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for series, marker in (("one-way, h_c = h", "o"), ("two-way, h_c = h", "s"), ("two-way, h_c = max(h, 5d)", "^")):
        rr = [r for r in rows if r["series"] == series]
        ax.loglog([r["wall_s"] for r in rr], [r["error"] for r in rr], marker=marker, label=series)
        for r in rr:
            ax.annotate(f"h/d={r['resolution']:g}", (r["wall_s"], r["error"]), fontsize=7)
    ax.axhline(sps.TOLERANCE, color="grey", ls="--", lw=0.8)
    ax.set_xlabel("wall time (s, 1 core)"); ax.set_ylabel("max relative velocity error")
    ax.set_title("Single-particle sedimentation: error against cost"); ax.legend(); ax.grid(alpha=0.3, which="both")
    fig.tight_layout(); fig.savefig(DOCS / "sps_error_vs_cost.png", dpi=120)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
