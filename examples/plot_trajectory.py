#!/usr/bin/env python3
"""Draws a task from an `mmrel run --json` report (a scenario whose arms follow trajectories): Pf(t) of
each arm (and follower) and of the series (and parallel) system at each step, analytic (linear-exact, fosm) and sampled
with its confidence interval, and on the right each first-passage probability (fails at any step)
against its first_order bounds (the marginals only) its hunter bounds (pairs of consecutive steps) and its outcrossing estimate (Rice). Needs Debian's python3-matplotlib.

    mmrel run examples/trajectory-transport.json --json task.json
    python3 examples/plot_trajectory.py task.json trajectory.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def sampled(steps):
    """Times, estimates and interval ends of the steps that were sampled with at least one failure."""
    rows = [(s["t"], s["mc"]["pf"], s["mc"]["ci"]) for s in steps if "mc" in s and s["mc"]["pf"] > 0]
    return [r[0] for r in rows], [r[1] for r in rows], [r[2][0] for r in rows], [r[2][1] for r in rows]


def ci_label(report):
    """The intervals' level: per check, the report's family-wise confidence spread over its intervals."""
    testing = report.get("run", {}).get("multiple_testing")
    return "%.4g%% CI" % (100 * testing["per_check_confidence"]) if testing else "CI"


def draw_steps(ax, task, ci):
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
    for k, c in enumerate(task["components"]):
        colour = colours[k % len(colours)]
        t = [s["t"] for s in c["steps"]]
        ax.plot(t, [s["pf_linear_exact"] for s in c["steps"]], color=colour, label=c["name"] + " linear-exact")
        ax.plot(t, [s["pf_fosm"] for s in c["steps"]], color=colour, linestyle=":", label=c["name"] + " fosm")
        ts, p, lo, hi = sampled(c["steps"])
        ax.fill_between(ts, lo, hi, color=colour, alpha=0.2, linewidth=0)
        ax.plot(ts, p, color=colour, linestyle="none", marker=".", markersize=2)
    for key, colour in (("series", "black"), ("parallel", "tab:gray")):
        if key not in task:
            continue
        steps = task[key]["steps"]
        ts, p, lo, hi = sampled(steps)
        ax.fill_between(ts, lo, hi, color=colour, alpha=0.25, linewidth=0, label=key + ", sampled " + ci)
        ax.plot(ts, p, color=colour, linewidth=0.8)
    ax.set_yscale("log")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("failure probability at step t")
    ax.set_title("Pf(t) along the task")
    ax.legend(fontsize=6, ncol=2)


def draw_first_passage(ax, task, ci):
    figures = task["components"] + [dict(task[k], name=k) for k in ("series", "parallel") if k in task]
    for k, f in enumerate(figures):
        passage = f["first_passage"]
        for method, colour, width in (("first_order", "tab:gray", 6), ("hunter", "tab:blue", 3)):
            if method not in passage["bounds"]:
                continue
            lower, upper = passage["bounds"][method]
            ax.plot([k, k], [lower, upper], color=colour, linewidth=width, solid_capstyle="butt",
                    label="bounds (%s)" % method if k == 0 else None)
        rice = passage.get("outcrossing", {})
        if rice.get("applies"):
            ax.plot([k - 0.25], [rice["pf"]], color="tab:red", marker="x", linestyle="none",
                    label="outcrossing estimate (Rice)" if k == 0 else None)
        if "mc" in passage:
            lo, hi = passage["mc"]["ci"]
            ax.errorbar([k + 0.25], [passage["mc"]["pf"]], yerr=[[passage["mc"]["pf"] - lo], [hi - passage["mc"]["pf"]]],
                        color="black", marker="o", markersize=3, capsize=3,
                        label="first passage, sampled " + ci if k == 0 else None)
    ax.set_xticks(range(len(figures)), [f["name"] for f in figures], fontsize=7)
    ax.set_yscale("log")
    ax.set_title("first passage (fails at any step)")
    ax.legend(fontsize=6)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        report = json.load(f)
    if "trajectory" not in report:
        sys.exit(sys.argv[1] + ": the report has no trajectory (its scenario's arms follow none)")
    task = report["trajectory"]
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2), gridspec_kw={"width_ratios": [2.2, 1]})
    draw_steps(left, task, ci_label(report))
    draw_first_passage(right, task, ci_label(report))
    fig.suptitle("%s: %d steps, %d samples" % (report["scenario"]["name"], len(task["steps"]), task["samples"]))
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=130)


if __name__ == "__main__":
    main()
