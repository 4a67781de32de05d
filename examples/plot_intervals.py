#!/usr/bin/env python3
"""Draws the paper's Fig. 8 from an `mmrel run --json` report: the wide and narrow failure-probability
intervals of the series and the parallel system, with the sampled estimates and their confidence
intervals overlaid. Needs Debian's python3-matplotlib.

    mmrel run --json report.json && python3 examples/plot_intervals.py report.json intervals.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def panel(ax, system, title):
    candidates = [("wide", "wide bound (Cornell)", "tab:blue"), ("narrow", "narrow bound (Ditlevsen)", "tab:orange"),
                  ("narrow_best_order", "narrow, best ordering", "tab:green"), ("hunter", "Hunter", "tab:purple"),
                  ("lp", "LP (Song & Der Kiureghian)", "tab:red")]
    methods = [m for m in candidates if m[0] in system]
    for k, (key, label, colour) in enumerate(methods):
        lower, upper = system[key]
        ax.plot([k, k], [lower, upper], color=colour, linewidth=6, solid_capstyle="butt", label=label)
        ax.plot([k - 0.2, k + 0.2], [lower, lower], color=colour)
        ax.plot([k - 0.2, k + 0.2], [upper, upper], color=colour)
    mc = system.get("mc")
    if mc is not None:
        lo, hi = mc["ci"]
        x = len(methods) - 0.5
        ax.errorbar([x], [mc["p"]], yerr=[[mc["p"] - lo], [hi - mc["p"]]], fmt="o", color="black", capsize=6,
                    label="Monte Carlo, %g%% CI" % (100 * mc["confidence"]))
        ax.axhline(mc["p"], color="black", linestyle=":", linewidth=0.8)
    ax.set_xticks([])
    ax.set_yscale("log")
    ax.set_ylabel("failure probability")
    ax.set_title(title)
    ax.legend(fontsize=8, loc="best")


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: plot_intervals.py REPORT.json OUT.png")
    with open(sys.argv[1]) as f:
        report = json.load(f)
    systems = [("series", "(a) series system")]
    if "parallel" in report:
        systems.append(("parallel", "(b) parallel system"))
    fig, axes = plt.subplots(1, len(systems), figsize=(5.5 * len(systems), 4.5), squeeze=False)
    for ax, (key, title) in zip(axes[0], systems):
        panel(ax, report[key], title)
    fig.suptitle("%s: analytic intervals and sampled estimates" % report["scenario"]["name"], fontsize=10)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
