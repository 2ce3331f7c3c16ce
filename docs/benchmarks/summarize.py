#!/usr/bin/env python3
"""Summarise the criterion results of `cargo bench -p invariance-control` into the
markdown tables of BENCHMARKS.md and plot the cost per sample against the number of
constraints l.

Usage (from the repository root, after the benches ran):

    python3 docs/benchmarks/summarize.py [target/criterion] > docs/benchmarks/results.md

Every number comes from criterion's files of the last run of each benchmark:
`new/estimates.json` (median and its 95 % bootstrap confidence interval) and
`new/sample.json` (per-sample times, from which p5 and p95 of the time per
iteration are taken). Needs matplotlib for the plot (`pip install matplotlib`).
"""

import json
import math
import os
import sys

ROOT = sys.argv[1] if len(sys.argv) > 1 else "target/criterion"
HERE = os.path.dirname(os.path.abspath(__file__))


def load(*parts):
    """Median, its CI, p5 and p95 (ns per iteration) of one benchmark, or None."""
    path = os.path.join(ROOT, *parts, "new")
    try:
        with open(os.path.join(path, "estimates.json")) as f:
            est = json.load(f)
        with open(os.path.join(path, "sample.json")) as f:
            sample = json.load(f)
    except FileNotFoundError:
        return None
    per_iter = sorted(t / n for t, n in zip(sample["times"], sample["iters"]))

    def quantile(q):
        k = (len(per_iter) - 1) * q
        lo, hi = math.floor(k), math.ceil(k)
        return per_iter[lo] + (per_iter[hi] - per_iter[lo]) * (k - lo)

    med = est["median"]
    return {
        "median": med["point_estimate"],
        "lo": med["confidence_interval"]["lower_bound"],
        "hi": med["confidence_interval"]["upper_bound"],
        "p5": quantile(0.05),
        "p95": quantile(0.95),
        "samples": len(per_iter),
    }


def fmt(ns):
    if ns is None:
        return "-"
    if ns < 1e3:
        return f"{ns:.0f} ns"
    if ns < 1e6:
        return f"{ns / 1e3:.3g} us"
    if ns < 1e9:
        return f"{ns / 1e6:.3g} ms"
    return f"{ns / 1e9:.3g} s"


def cell(r):
    if r is None:
        return "-"
    return f"{fmt(r['median'])} ({fmt(r['lo'])}-{fmt(r['hi'])}; p5-p95 {fmt(r['p5'])}-{fmt(r['p95'])})"


def ratio(a, b):
    if a is None or b is None:
        return "-"
    return f"{b['median'] / a['median']:.0f}x"


out = []
out.append("Median per sample, with the 95 % confidence interval of the median and the "
           "5th-95th percentiles of the per-sample means, from criterion's files in "
           f"`{ROOT}`.\n")

# The paper's plant: every law at every state.
laws = ["standard", "euler", "novel", "cbf_qp", "cbf_qp_reused"]
states = ["none", "one", "two", "one_case_b", "two_case_b"]
out.append("### Paper plant (SPEC 8), one `InvarianceFilter::step`\n")
out.append("| state | " + " | ".join(laws) + " | cbf_qp / novel | cbf_qp_reused / novel |")
out.append("|---" * (len(laws) + 3) + "|")
for s in states:
    rows = {law: load("paper_plant", law, s) for law in laws}
    if all(v is None for v in rows.values()):
        continue
    out.append(f"| {s} | " + " | ".join(cell(rows[law]) for law in laws)
               + f" | {ratio(rows['novel'], rows['cbf_qp'])}"
               + f" | {ratio(rows['novel'], rows['cbf_qp_reused'])} |")
out.append("")

# Scaling in l.
scaling = {}
for m in (3, 7):
    group = f"scaling_m{m}"
    out.append(f"### Scaling, double integrators, m = {m}, three active\n")
    out.append("| l | novel | novel per constraint | cbf_qp | cbf_qp_reused | cbf_qp / novel | cbf_qp_reused / novel |")
    out.append("|---|---|---|---|---|---|---|")
    for l in (4, 16, 64, 256, 1024):
        novel = load(group, "novel", str(l))
        cbf = load(group, "cbf_qp", str(l))
        reused = load(group, "cbf_qp_reused", str(l))
        scaling[(m, l)] = (novel, cbf)
        per = fmt(novel["median"] / l) if novel else "-"
        out.append(f"| {l} | {cell(novel)} | {per} | {cell(cbf)} | {cell(reused)} "
                   f"| {ratio(novel, cbf)} | {ratio(novel, reused)} |")
    out.append("")

out.append("### Relative degree, chains of integrators, m = 3, three active\n")
out.append("| r | l | novel | cbf_qp | cbf_qp / novel |")
out.append("|---|---|---|---|---|")
for r in (1, 2, 3):
    for l in (16, 256):
        group = f"relative_degree_r{r}_m3"
        novel = load(group, "novel", str(l))
        cbf = load(group, "cbf_qp", str(l))
        out.append(f"| {r} | {l} | {cell(novel)} | {cell(cbf)} | {ratio(novel, cbf)} |")
out.append("")

out.append("### Automatic against analytic derivatives, paper plant\n")
out.append("| path | model evaluation | step, novel law, two active |")
out.append("|---|---|---|")
for path in ("autodiff", "analytic", "linear"):
    ev = load("autodiff_evaluate", path)
    st = load("autodiff_step_novel_two", path)
    out.append(f"| {path} | {cell(ev)} | {cell(st)} |")
out.append("")

fig3 = []
for variant_dir in sorted(os.listdir(ROOT)) if os.path.isdir(ROOT) else []:
    if variant_dir.startswith("paper_fig3"):
        for sub, _, files in os.walk(os.path.join(ROOT, variant_dir)):
            if sub.endswith(os.sep + "new") and "estimates.json" in files:
                rel = os.path.relpath(os.path.dirname(sub), ROOT)
                fig3.append((rel, load(rel)))
if fig3:
    out.append("### Whole paper-fig3 scenario\n")
    out.append("| benchmark | time |")
    out.append("|---|---|")
    for rel, r in sorted(fig3):
        out.append(f"| {rel} | {cell(r)} |")
    out.append("")

print("\n".join(out))

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.stderr.write("matplotlib missing: no plot\n")
    sys.exit(0)

fig, ax = plt.subplots(figsize=(7, 4.5))
styles = {"novel": "o-", "cbf_qp": "s--"}
for m, colour in ((3, "tab:blue"), (7, "tab:red")):
    for k, law in enumerate(("novel", "cbf_qp")):
        pts = [(l, scaling[(m, l)][k]) for l in (4, 16, 64, 256, 1024) if scaling[(m, l)][k]]
        if not pts:
            continue
        ls = [p[0] for p in pts]
        med = [p[1]["median"] / 1e3 for p in pts]
        err = [[(p[1]["median"] - p[1]["p5"]) / 1e3 for p in pts],
               [(p[1]["p95"] - p[1]["median"]) / 1e3 for p in pts]]
        ax.errorbar(ls, med, yerr=err, fmt=styles[law], color=colour, capsize=3,
                    label=f"{'novel law' if law == 'novel' else 'CBF-QP'}, m = {m}")
ref = [(l, scaling[(7, 1024)][0]["median"] / 1e3 * l / 1024) for l in (4, 1024)] \
    if scaling.get((7, 1024), (None,))[0] else []
if ref:
    ax.plot([r[0] for r in ref], [r[1] for r in ref], ":", color="grey",
            label="linear in l (through novel, m = 7, l = 1024)")
ax.plot([1024], [50], "k*", markersize=11, label="target: 50 us at l = 1024, m = 7")
ax.set_xscale("log", base=2)
ax.set_yscale("log")
ax.set_xlabel("number of constraints l (three active)")
ax.set_ylabel("time per sample [us] (median, p5-p95)")
ax.set_title("Cost per sample against l, double integrators (cargo bench --bench scaling)")
ax.title.set_fontsize(9)
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(os.path.join(HERE, "scaling.png"), dpi=120)
fig.savefig(os.path.join(HERE, "scaling.svg"))
sys.stderr.write(f"wrote {os.path.join(HERE, 'scaling.png')}\n")
