"""The paper's numerical example from Python: runs scenarios/paper-fig3.toml
(3 variants x 4 laws x 60 s at 1 kHz) through `run_scenario`, prints the metrics
and draws Fig. 3 a-c (the trajectories in the plane with the boundaries) with
matplotlib.

    pip install matplotlib
    python python/examples/paper_fig3.py [--out DIR] [--scenario FILE] [--show]

Writes DIR/fig3-matplotlib.png (default DIR: results-python) next to the files
that `invctl run` writes (metrics.json, summary.md, one CSV per run).
"""

import argparse
import pathlib

import numpy as np

import invariance_control as ic

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "paper-fig3.toml"
# normal . q + offset <= 0: the three shared planes and each variant's tilted one.
SHARED = [((-1.0, 0.0), 0.57), ((0.0, -1.0), 0.13), ((1.0, 0.0), -0.70)]
TILTED = {"h1": ((0.86, 1.0), -1.0), "h2": ((0.0, 1.0), -0.4), "h3": ((-2.0, 1.0), 1.0)}
COLOURS = {"unfiltered": "grey", "standard": "tab:red", "euler": "tab:orange", "novel": "tab:blue"}


def boundary(ax, normal, offset, box):
    """Draws the line normal . q + offset = 0 inside box = (x0, x1, y0, y1)."""
    (n1, n2), (x0, x1, y0, y1) = normal, box
    if abs(n2) > abs(n1):
        xs = np.array([x0, x1])
        ax.plot(xs, -(offset + n1 * xs) / n2, "k-", lw=0.8)
    else:
        ys = np.array([y0, y1])
        ax.plot(-(offset + n2 * ys) / n1, ys, "k-", lw=0.8)


def main(argv=None):
    parser = argparse.ArgumentParser(description="Fig. 3 of the paper with matplotlib")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("results-python"))
    parser.add_argument("--scenario", type=pathlib.Path, default=SCENARIO,
                        help="a scenario with the variants h1-h3 (default: the paper's)")
    parser.add_argument("--show", action="store_true", help="open a window as well")
    args = parser.parse_args(argv)

    records = ic.run_scenario(args.scenario, args.out, figures=False)
    print("| variant | law | max_violation | corrective_steps | switches |")
    print("|---|---|---:|---:|---:|")
    for r in records:
        print(f"| {r['variant']} | {r['law']} | {r['max_violation']:.3e} "
              f"| {r['corrective_steps']} | {r['switches']} |")

    import matplotlib

    if not args.show:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    box = (0.52, 0.75, 0.10, 0.48)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.6), sharey=True)
    for ax, (variant, tilted) in zip(axes, TILTED.items()):
        for i, (law, colour) in enumerate(COLOURS.items()):
            # Columns 1, 2 and 7, 8 of VARIANT-LAW.csv: q1, q2 and y_des1, y_des2.
            data = np.loadtxt(args.out / f"{variant}-{law}.csv", delimiter=",",
                              skiprows=1, usecols=(1, 2, 7, 8))
            if i == 0:
                ax.plot(data[:, 2], data[:, 3], "k--", lw=0.6, label="reference")
            ax.plot(data[:, 0], data[:, 1], color=colour, lw=1.6 - 0.3 * i, label=law)
        for normal, offset in SHARED + [tilted]:
            boundary(ax, normal, offset, box)
        ax.set_xlim(box[0], box[1])
        ax.set_ylim(box[2], box[3])
        ax.set_aspect("equal")
        ax.set_title(f"{variant}")
        ax.set_xlabel("x1 [m]")
    axes[0].set_ylabel("x2 [m]")
    axes[0].legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    figure = args.out / "fig3-matplotlib.png"
    fig.savefig(figure, dpi=150)
    print(f"wrote {figure}")
    if args.show:
        plt.show()
    return records, figure


if __name__ == "__main__":
    main()
