#!/usr/bin/python3
"""Figures of `fopid paper` from the data it wrote (DIR/data/*.csv, DIR/results.json).

Usage: plot_paper.py DIR      (run by `fopid paper`; the system python3 with matplotlib)

Writes DIR/figures/<name>.png and .svg for every figure the report refers to: the paper's
Figs. 5-12 and the extra feasibility and robustness figures. Each file is written to a
temporary name in the same folder and renamed, so a folder never holds a truncated figure.
The C++ side computes every number; this script only draws.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

GAINS = [("fopid", "FOPID (tuned)", "tab:blue", 1.6),
         ("iopid", "IOPID (tuned)", "tab:red", 1.3),
         ("table2", "Table 2", "tab:green", 1.0)]
ALGORITHM_COLOURS = {"gwo": "tab:blue", "sga": "tab:red", "pso": "tab:orange",
                     "de": "tab:purple", "cmaes": "tab:brown"}


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {key: [row[key] for row in rows] for key in (rows[0].keys() if rows else [])}


def floats(values):
    return [float(v) for v in values]


def windowed(data, window):
    """The rows of `data` with t inside `window` (so the y axis scales to what is shown)."""
    if not window:
        return data
    t = floats(data["t"])
    keep = [i for i, x in enumerate(t) if window[0] <= x <= window[1]]
    return {key: [values[i] for i in keep] for key, values in data.items()}


def save(fig, out_dir, name):
    for ext in ("png", "svg"):
        final = os.path.join(out_dir, name + "." + ext)
        tmp = os.path.join(out_dir, "." + name + "." + ext + ".tmp")
        fig.savefig(tmp, format=ext, dpi=130, bbox_inches="tight")
        os.replace(tmp, final)
    plt.close(fig)


def joint_grid(n, title):
    cols = 3
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(13, 3.3 * rows), sharex=True, squeeze=False)
    fig.suptitle(title)
    return fig, [ax for row in axes for ax in row]


def dof_of(data):
    return sum(1 for key in data if key.startswith("qd_"))


def per_joint_figure(data, quantity, ylabel, title, limits=None, reference=False,
                     joints=None, window=None):
    n = dof_of(data)
    joints = list(range(n)) if joints is None else joints
    data = windowed(data, window)
    t = floats(data["t"])
    fig, axes = joint_grid(len(joints), title)
    for ax, j in zip(axes, joints):
        if reference:
            ax.plot(t, floats(data["qd_%d" % (j + 1)]), "k--", lw=1.2, label="reference")
        for key, label, colour, width in GAINS:
            ax.plot(t, floats(data["%s_%s_%d" % (key, quantity, j + 1)]), color=colour, lw=width,
                    label=label)
        if limits is not None:
            for sign in (1, -1):
                ax.axhline(sign * limits[j], color="0.4", ls="--", lw=1,
                           label="limit (eq. 23)" if sign == 1 else None)
        if window:
            ax.set_xlim(*window)
        ax.set_title("joint %d" % (j + 1))
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    for ax in axes[len(joints):]:
        ax.set_visible(False)
    for ax in axes[max(0, len(joints) - 3):len(joints)]:
        ax.set_xlabel("t [s]")
    axes[0].legend(fontsize=8, loc="best")
    fig.tight_layout()
    return fig


def feasibility_figure(out_dir, data_dir):
    f = read_csv(os.path.join(data_dir, "feasibility.csv"))
    joints = ["J" + j for j in f["joint"]]
    peak = floats(f["peak_required_Nm"])
    limit = floats(f["limit_Nm"])
    fig, ax = plt.subplots(figsize=(8, 4))
    x = range(len(joints))
    ax.bar([i - 0.2 for i in x], peak, 0.4, label="peak |τ| the reference needs")
    ax.bar([i + 0.2 for i in x], limit, 0.4, color="0.6", label="limit (eq. 23)")
    for i, (p, lim) in enumerate(zip(peak, limit)):
        if p > lim:
            ax.annotate("infeasible", (i - 0.2, p), ha="center", va="bottom", color="tab:red")
    ax.set_xticks(list(x))
    ax.set_xticklabels(joints)
    ax.set_ylabel("torque [N·m]")
    ax.set_title("Feasibility of the reference: M q̈_d + C q̇_d + G vs the torque limits")
    ax.legend()
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    save(fig, out_dir, "feasibility")


def disturbance_figure(out_dir, data, limits, joints, window, name, title):
    data = windowed(data, window)
    t = floats(data["t"])
    fig, axes = joint_grid(len(joints), title)
    for ax, j in zip(axes, joints):
        for key, label, colour, width in GAINS:
            ax.plot(t, floats(data["%s_tau_%d" % (key, j + 1)]), color=colour, lw=width,
                    label=label)
        ax.plot(t, floats(data["tau_ext_%d" % (j + 1)]), color="k", lw=1.5,
                label="external disturbance τ_ext")
        ax.axhline(limits[j], color="0.4", ls="--", lw=1, label="limit (eq. 23)")
        ax.axhline(-limits[j], color="0.4", ls="--", lw=1)
        ax.set_xlim(*window)
        ax.set_title("joint %d" % (j + 1))
        ax.set_ylabel("τ [N·m]")
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
    for ax in axes[len(joints):]:
        ax.set_visible(False)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    save(fig, out_dir, name)


def noise_figures(out_dir, data, joint, window, name, title):
    data = windowed(data, window)
    t = floats(data["t"])
    j = joint + 1
    fig, axes = plt.subplots(1, 2, figsize=(13, 4))
    qd = floats(data["qd_%d" % j])
    for ax, (key, label, colour, _) in zip(axes, GAINS[:2]):
        # Relative to the reference: the noise (mrad) would be invisible on the joint's travel.
        measured = [m - r for m, r in zip(floats(data["%s_qm_%d" % (key, j)]), qd)]
        true = [q - r for q, r in zip(floats(data["%s_q_%d" % (key, j)]), qd)]
        ax.plot(t, measured, color="0.6", lw=0.8, label="measured − reference (with noise)")
        ax.plot(t, true, color=colour, lw=1.6, label="true − reference")
        ax.set_xlim(*window)
        ax.set_title("%s, joint %d" % (label, j))
        ax.set_xlabel("t [s]")
        ax.set_ylabel("q − q_d [rad]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title("Fig. 10: sensor noise on the position measurement"))
    fig.tight_layout()
    save(fig, out_dir, name("fig10_noise_measurement"))

    fig, axes = plt.subplots(1, 2, figsize=(13, 4))
    for key, label, colour, width in GAINS:
        axes[0].plot(t, floats(data["%s_e_%d" % (key, j)]), color=colour, lw=width, label=label)
        axes[1].plot(t, floats(data["%s_tau_%d" % (key, j)]), color=colour, lw=width, label=label)
    axes[0].set_ylabel("true error e [rad]")
    axes[1].set_ylabel("applied torque τ [N·m]")
    for ax in axes:
        ax.set_xlim(*window)
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title("Fig. 11: effect of the sensor noise on joint %d" % j))
    fig.tight_layout()
    save(fig, out_dir, name("fig11_noise_error"))


def optimiser_figure(out_dir, data_dir):
    s = read_csv(os.path.join(data_dir, "optimiser_summary.csv"))
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.5), sharey=True)
    if s:
        for algorithm in dict.fromkeys(s["algorithm"]):
            idx = [i for i, a in enumerate(s["algorithm"]) if a == algorithm]
            runs = int(s["runs"][idx[0]])
            colour = ALGORITHM_COLOURS.get(algorithm, None)
            med = [float(s["median_best_cost"][i]) for i in idx]
            lo = [float(s["min_best_cost"][i]) for i in idx]
            hi = [float(s["max_best_cost"][i]) for i in idx]
            for ax, xkey in zip(axes, ("fevals", "median_cpu_seconds")):
                x = [float(s[xkey][i]) for i in idx]
                ax.plot(x, med, color=colour, lw=1.8,
                        label="%s (median of %d seeds)" % (algorithm.upper(), runs))
                ax.fill_between(x, lo, hi, color=colour, alpha=0.15)
    axes[0].set_xlabel("fitness evaluations")
    axes[1].set_xlabel("CPU time [s] (one thread per run)")
    axes[0].set_ylabel("best J = ITAE + torque penalty")
    for ax in axes:
        ax.set_yscale("log")
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=8)
    fig.suptitle("Fig. 12: fitness evolution, median and range (shaded) over seeds")
    fig.tight_layout()
    save(fig, out_dir, "fig12_optimisers")


def robustness_figure(out_dir, data_dir, results):
    r = read_csv(os.path.join(data_dir, "robustness.csv"))
    variants = list(dict.fromkeys(r["variant"])) if r else []
    last = list(results["tracks"].values())[-1]
    nominal = {key: last["cases"]["nominal"][key] for key, _, _, _ in GAINS}
    sets = list(GAINS)
    robust = results.get("robust_tuning", {})
    if robust.get("tuned"):  # the robust-tuned FOPID, its nominal bar from its own run
        sets.append(("fopid_robust", "FOPID (robust-tuned)", "tab:purple", 1.6))
        nominal["fopid_robust"] = robust["nominal_run"]
    labels = ["nominal"] + variants
    fig, ax = plt.subplots(figsize=(12, 4.5))
    width = 0.8 / len(sets)
    for k, (key, label, colour, _) in enumerate(sets):
        values = [nominal[key]["itae"]]
        diverged = [nominal[key]["diverged"]]
        for v in variants:
            i = [n for n in range(len(r["variant"])) if r["variant"][n] == v and r["gains"][n] == key][0]
            values.append(float(r["itae"][i]))
            diverged.append(r["diverged"][i] == "1")
        xs = [i + (k - (len(sets) - 1) / 2) * width for i in range(len(labels))]
        ax.bar(xs, values, width, color=colour, label=label)
        for x, v, d in zip(xs, values, diverged):
            if d:
                ax.annotate("div.", (x, v), ha="center", va="bottom", fontsize=7, color="k")
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels, rotation=20)
    ax.set_yscale("log")
    ax.set_ylabel("ITAE [rad·s²]")
    ax.set_title("Robustness: tuned gains on other plants and operator methods (div. = diverged)")
    ax.grid(alpha=0.3, axis="y", which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, out_dir, "robustness")


def track_figures(out_dir, data_dir, key, track):
    """Figs. 5-11 of one task ("paper": unprefixed files; others prefixed with the key)."""
    def name(base):
        return base if key == "paper" else key + "-" + base

    def title(text):
        return text if key == "paper" else text + " [" + key + " task]"

    limits = track["torque_limit"]
    nominal = read_csv(os.path.join(data_dir, name("nominal") + ".csv"))
    save(per_joint_figure(nominal, "q", "q [rad]", title("Fig. 5: position tracking"),
                          reference=True), out_dir, name("fig05_tracking"))
    save(per_joint_figure(nominal, "e", "e = q_d − q [rad]", title("Fig. 6: tracking errors")),
         out_dir, name("fig06_errors"))
    save(per_joint_figure(nominal, "tau", "τ applied [N·m]",
                          title("Fig. 7: torque of each actuator"), limits=limits),
         out_dir, name("fig07_torques"))

    impulse = read_csv(os.path.join(data_dir, name("impulse") + ".csv"))
    response = track["impulse_response"]["fopid"]
    joints = [int(j) - 1 for j in response["joints"]] or [0]
    start = response.get("start") or 0.0
    window = (max(0.0, start - 1.0), min(float(impulse["t"][-1]), start + 3.0))
    disturbance_figure(out_dir, impulse, limits, joints, window, name("fig08_disturbance"),
                       title("Fig. 8: applied torque with the impulse disturbance"))
    save(per_joint_figure(impulse, "e", "e [rad]",
                          title("Fig. 9: errors with the impulse disturbance"),
                          joints=joints, window=window),
         out_dir, name("fig09_disturbance_error"))

    noise = read_csv(os.path.join(data_dir, name("noise") + ".csv"))
    nr = track["noise_response"]["fopid"]
    joint = int(nr["joints"][0]) - 1 if nr["joints"] else 0
    t_end = float(noise["t"][-1])
    noise_window = (max(0.0, (nr.get("start") or 0.0) - 1.0),
                    min(t_end, (nr.get("end") or t_end) + 1.0))
    noise_figures(out_dir, noise, joint, noise_window, name, title)


def main(argv):
    if len(argv) != 2:
        sys.stderr.write("usage: plot_paper.py DIR\n")
        return 2
    root = argv[1]
    data_dir = os.path.join(root, "data")
    out_dir = os.path.join(root, "figures")
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(root, "results.json")) as f:
        results = json.load(f)

    feasibility_figure(out_dir, data_dir)

    for key, track in results["tracks"].items():
        track_figures(out_dir, data_dir, key, track)

    optimiser_figure(out_dir, data_dir)
    robustness_figure(out_dir, data_dir, results)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
