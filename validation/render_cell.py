#!/usr/bin/env python3
"""Side views of the poppy-seed cell (as in the review's Fig. 4): seeds and liquid in a slab
|y| < w/2 through the axis, from the text dumps of in.cell (`-var ndump N`).

    validation/render_cell.py DUMP [DUMP ...] [--slab 2e-3] [--out DIR]

One PNG per dump, next to it (or in --out): seeds as circles to scale, liquid particles as
dots coloured by their speed."""
import argparse
from pathlib import Path

import numpy as np

R_CELL, H_CELL = 11.5e-3, 30.0e-3


def read_dump(path):
    """(step, columns dict) of a LIGGGHTS text dump with one snapshot."""
    lines = Path(path).read_text().splitlines()
    step = int(lines[lines.index("ITEM: TIMESTEP") + 1])
    head = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    names = lines[head].split()[2:]
    data = np.array([l.split() for l in lines[head + 1:] if l.strip()], dtype=float).reshape(-1, len(names))
    return step, {n: data[:, k] for k, n in enumerate(names)}


def render(path, slab=2e-3, out_dir=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection

    step, a = read_dump(path)
    near = np.abs(a["y"]) < slab / 2
    seeds, liquid = near & (a["type"] == 1), near & (a["type"] == 2)
    fig, ax = plt.subplots(figsize=(4.2, 5.2))
    ax.add_collection(EllipseCollection(2 * a["radius"][seeds], 2 * a["radius"][seeds], 0, units="xy",
                                        offsets=np.c_[a["x"][seeds], a["z"][seeds]], transOffset=ax.transData,
                                        facecolors="#8a6d3b", edgecolors="none", alpha=0.8))
    speed = np.sqrt(a["vx"] ** 2 + a["vy"] ** 2 + a["vz"] ** 2)[liquid]
    sc = ax.scatter(a["x"][liquid], a["z"][liquid], c=speed, s=3, cmap="Blues", vmin=0)
    ax.plot([-R_CELL, -R_CELL, R_CELL, R_CELL], [H_CELL, 0, 0, H_CELL], "k-", lw=1)
    ax.set_xlim(-1.05 * R_CELL, 1.05 * R_CELL)
    ax.set_ylim(-0.5e-3, 1.02 * H_CELL)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(f"step {step}: {int(seeds.sum())} seeds, {int(liquid.sum())} liquid in the slab", fontsize=9)
    if liquid.any():
        fig.colorbar(sc, ax=ax, label="liquid speed (m/s)", shrink=0.7)
    fig.tight_layout()
    target = Path(out_dir or Path(path).parent) / (Path(path).name + ".png")
    fig.savefig(target, dpi=110)
    plt.close(fig)
    return target


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dumps", nargs="+")
    ap.add_argument("--slab", type=float, default=2e-3, help="slab width through the axis (m)")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    for d in args.dumps:
        print(render(d, args.slab, args.out))


if __name__ == "__main__":
    main()
