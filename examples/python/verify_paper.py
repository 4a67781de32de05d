#!/usr/bin/env python3
"""Verify the paper's example from Python and draw it: the analytic failure-probability intervals of
the series and the parallel system with the sampled estimates and their confidence intervals, and a
histogram of one arm's sampled position error |e| with delta marked. Needs Debian's python3-matplotlib.

    PYTHONPATH=build/release/python python3 examples/python/verify_paper.py [picture.png]
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import mmrel  # noqa: E402

SAMPLES, SEED = 20_000_000, 7
COLOURS = plt.get_cmap("tab10").colors


def interval_panel(ax, figure):
    """Every analytic interval of a system figure beside the sampled estimate and its interval."""
    intervals = figure.checks
    for k, check in enumerate(intervals):
        lower, upper = check.value
        colour = COLOURS[k % len(COLOURS)]
        label = "%s [%.4f, %.4f] (%s)" % (check.method, lower, upper, check.verdict)
        ax.plot([k, k], [lower, upper], color=colour, linewidth=6, solid_capstyle="butt", label=label)
        ax.plot([k - 0.25, k + 0.25], [lower, lower], color=colour)  # visible when lower == upper
        ax.plot([k - 0.25, k + 0.25], [upper, upper], color=colour)
    lo, hi = figure.estimate.interval
    x = len(intervals)
    ax.errorbar([x], [figure.estimate.p], yerr=[[figure.estimate.p - lo], [hi - figure.estimate.p]], fmt="ko",
                capsize=6, label="sampled, %g%% interval" % (100 * figure.estimate.confidence))
    ax.set_xticks(range(x + 1), [c.method for c in intervals] + ["sampled"], rotation=35, ha="right")
    ax.set_title("%s system" % figure.name)
    ax.set_ylabel("failure probability")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.32), ncol=2)  # below: bars stay visible


def main(path):
    scenario = mmrel.default_scenario()
    report = mmrel.verify(scenario, estimator="crude", samples=SAMPLES, seed=SEED)
    for f in report.figures:
        print("%-12s p = %.6f  %s" % (f.name, f.estimate.p, f.verdicts))
    fig, axes = plt.subplots(1, 3, figsize=(15, 6.5))
    interval_panel(axes[0], report.figure("series"))
    interval_panel(axes[1], report.figure("parallel"))
    eps = mmrel.sample_errors(scenario, "R1", 1_000_000, seed=SEED)
    axes[2].hist(eps, bins=200, density=True, color="tab:gray")
    axes[2].axvline(scenario.delta, color="tab:red", label="delta = %g mm" % scenario.delta)
    axes[2].set_title("R1: sampled |e|, the first 1e6 samples")
    axes[2].set_xlabel("|e|, mm")
    axes[2].legend()
    share = np.mean(eps > scenario.delta)
    axes[2].text(0.98, 0.6, "share of |e| > delta: %.4f" % share, transform=axes[2].transAxes, ha="right")
    fig.suptitle("%s: %d crude samples, seed %d (mmrel %s)" % (scenario.name, SAMPLES, SEED, mmrel.__version__))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print("wrote", path)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "verify-paper.png")
