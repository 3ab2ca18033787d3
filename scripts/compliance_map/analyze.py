"""Heatmaps, threshold tables and report.md from the collected results."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

from . import sim  # noqa: E402

METRICS = {
    "work": ("work_diff_pct", "|work difference| [% of elastic work]"),
    "force": ("max_ft_err_pct_f0", "max |FT rigid - FT elastic| [% F0]"),
    "peak": ("peak_ft_diff_pct_f0", "|peak-force difference| [% F0]"),
    "r2fm": ("r2_fm", "1 - modified R^2 of FM"),
    "r2lm": ("r2_lm", "1 - modified R^2 of LM"),
}


def mean_speed(df):
    """Mean length-change speed of the movement in LMopt/s."""
    return sim.AMPLITUDE / df["duration"]


def cost(df, conv, metric):
    col = f"{conv}_{METRICS[metric][0]}"
    v = df[col]
    return (1.0 - v) if metric.startswith("r2") else v.abs()


def worst(df, conv, metric, by):
    """Worst case over the grid axes not in `by` (ok rows only)."""
    ok = df[(df.status == "ok") & ~df.slack.fillna(False).astype(bool)].copy()
    ok["_c"] = cost(ok, conv, metric)
    return ok.groupby(by)["_c"].max()


def law_of(df):
    """The grid's forceVelocityLaw (1 for results written before the option)."""
    if "force_velocity_law" in df:
        return int(df.force_velocity_law.fillna(1).iloc[0])
    return 1


def heatmap(df, conv, metric, path, title):
    eps = sorted(df.eps0.unique())
    dirs = ["shortening", "lengthening"]
    lts = np.array(sorted(df.lts_ratio.unique()))
    durs = np.array(sorted(df.duration.unique()))
    w = worst(df, conv, metric, ["direction", "eps0", "duration", "lts_ratio"])
    fig, axes = plt.subplots(2, len(eps), figsize=(4.2 * len(eps), 7.2), squeeze=False,
                             sharex=True, sharey=True)
    norm = LogNorm(vmin=0.01, vmax=100.0)
    im = None
    for i, d in enumerate(dirs):
        for j, e in enumerate(eps):
            ax = axes[i][j]
            z = np.full((len(durs), len(lts)), np.nan)
            for a, T in enumerate(durs):
                for b, r in enumerate(lts):
                    z[a, b] = w.get((d, e, T, r), np.nan)
            speed = sim.AMPLITUDE / durs
            im = ax.pcolormesh(lts, speed, np.clip(z, 1e-3, 1e3), norm=norm,
                               cmap="viridis", shading="nearest")
            cs = ax.contour(lts, speed, z, levels=[1.0, 5.0], colors=["w", "r"],
                            linewidths=1.5)
            ax.clabel(cs, fmt={1.0: "1 %", 5.0: "5 %"}, fontsize=8)
            # lengthening faster than 0.9 beta: law 1's rigid force is regularised there
            if d == "lengthening" and law_of(df) == 1:
                lim = 0.9 * sim.model.BETA / sim.model.LMOPT / 1.875
                ax.axhline(lim, color="k", ls="--", lw=1)
                ax.text(lts[0], lim * 1.05, "rigid law regularised above", fontsize=7)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_title(f"{d}, eps0 = {e:g}", fontsize=10)
            if i == 1:
                ax.set_xlabel("LTs / LMopt")
            if j == 0:
                ax.set_ylabel("mean speed [LMopt/s] (0.2 LMopt in T)")
    fig.colorbar(im, ax=axes, shrink=0.8,
                 label=METRICS[metric][1] + ", worst activation (slack runs left out)")
    fig.suptitle(title, fontsize=11)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def share_map(df, path):
    ok = df[df.status == "ok"]
    g = ok[ok.activation == ok.activation.max()].groupby(["eps0", "duration", "lts_ratio"])
    s = g["share_path"].mean()
    eps = sorted(ok.eps0.unique())
    lts = np.array(sorted(ok.lts_ratio.unique()))
    durs = np.array(sorted(ok.duration.unique()))
    fig, axes = plt.subplots(1, len(eps), figsize=(4.2 * len(eps), 3.8), squeeze=False)
    for j, e in enumerate(eps):
        z = np.array([[s.get((e, T, r), np.nan) for r in lts] for T in durs])
        ax = axes[0][j]
        im = ax.pcolormesh(lts, sim.AMPLITUDE / durs, z, vmin=0, vmax=1, cmap="magma",
                           shading="nearest")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"eps0 = {e:g}", fontsize=10)
        ax.set_xlabel("LTs / LMopt")
        if j == 0:
            ax.set_ylabel("mean speed [LMopt/s]")
    fig.colorbar(im, ax=axes, label="tendon path share sum|dLT| / sum|dL|")
    fig.suptitle("Share of the length change taken by the tendon (elastic, a = 1, "
                 "mean of both directions)", fontsize=10)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def thresholds(df, conv, level):
    """Per eps0 and direction: for each speed, the smallest LTs/LMopt at which the worst
    case (over activation) of work or force error exceeds `level` percent."""
    wk = worst(df, conv, "work", ["direction", "eps0", "duration", "lts_ratio"])
    fc = worst(df, conv, "force", ["direction", "eps0", "duration", "lts_ratio"])
    c = np.maximum(wk, fc)
    rows = []
    for (d, e, T), sub in c.groupby(level=[0, 1, 2]):
        sub = sub.droplevel([0, 1, 2]).sort_index()
        over = sub[sub > level]
        rows.append(dict(direction=d, eps0=e, duration=T, speed=sim.AMPLITUDE / T,
                         lts_ratio=float(over.index.min()) if len(over) else np.inf))
    return rows


def fmt_lts(x):
    return "none <= 11" if not np.isfinite(x) else f"{x:.2g}"


def report(df, out_dir, bench=None, conv_main="rigidLoaded"):
    os.makedirs(out_dir, exist_ok=True)
    figs = []
    for conv, label in (("rigidLoaded", "rigid tendon held at its loaded start length"),
                        ("rigidLTs", "rigid tendon held at LTs")):
        for metric in ("work", "force", "r2fm"):
            name = f"heatmap-{conv}-{metric}.png"
            heatmap(df, conv, metric, os.path.join(out_dir, name),
                    f"Elastic vs {label}: {METRICS[metric][1]} (forceVelocityLaw {law_of(df)})")
            figs.append(name)
    share_map(df, os.path.join(out_dir, "heatmap-tendon-share.png"))
    figs.append("heatmap-tendon-share.png")
    n_err = int((df.status != "ok").sum())
    law = law_of(df)
    lines = ["# Tendon-compliance map: report", "",
             f"forceVelocityLaw = {law} "
             f"({'the thesis law (3.38)' if law == 1 else 'eccentricSaturating, docs/force-velocity.md'}). "
             f"{len(df)} grid points, {2 * len(df)} elastic-vs-rigid pairs "
             f"(two rigid conventions), {len(sim.MODES) * len(df)} simulations; "
             f"{n_err} grid points with a failed simulation (listed below); "
             f"{int(df.slack.fillna(False).astype(bool).sum())} points where a run's tendon went "
             "slack (FT < 0.5 % F0: shortening faster than the muscle can at that "
             "activation), kept in the results, left out of the maps and thresholds.", "",
             "Axes: " + ", ".join(f"{k} {sorted(df[k].unique())}" for k in
                                  ("eps0", "activation", "direction")),
             f"; LTs/LMopt {len(df.lts_ratio.unique())} values "
             f"{df.lts_ratio.min():.3g}-{df.lts_ratio.max():.3g}; durations "
             f"{len(df.duration.unique())} values {df.duration.min():.3g}-"
             f"{df.duration.max():.3g} s (a {sim.AMPLITUDE} LMopt minimum-jerk length change).", ""]
    for conv in ("rigidLoaded", "rigidLTs"):
        lines += [f"## Thresholds, {conv}", "",
                  "Smallest LTs/LMopt at which the worst case over activation of "
                  "max(|work difference| %, max |FT error| % F0) exceeds the level "
                  + ("(lengthening rows above the regularisation limit marked *)." if law == 1
                     else "(law 2 has no pole: nothing regularised)."), "",
                  "| direction | eps0 | T [s] | mean speed [LMopt/s] | > 1 % from LTs/LMopt | > 5 % from |",
                  "|---|---|---|---|---|---|"]
        t1 = thresholds(df, conv, 1.0)
        t5 = thresholds(df, conv, 5.0)
        lim = 0.9 * sim.model.BETA / sim.model.LMOPT / 1.875
        for a, b in zip(t1, t5):
            star = "*" if law == 1 and a["direction"] == "lengthening" and a["speed"] > lim else ""
            lines.append(f"| {a['direction']} | {a['eps0']:g} | {a['duration']:.3g} | "
                         f"{a['speed']:.3g}{star} | {fmt_lts(a['lts_ratio'])} | "
                         f"{fmt_lts(b['lts_ratio'])} |")
        lines.append("")
    if bench:
        lines += ["## Throughput", "", bench, ""]
    errs = df[df.status != "ok"]
    lines += ["## Failed simulations", ""]
    if len(errs):
        lines += ["| point | lts_ratio | eps0 | T | a | direction | error |", "|---|---|---|---|---|---|---|"]
        for _, r in errs.head(50).iterrows():
            lines.append(f"| {r.point_id} | {r.lts_ratio:.3g} | {r.eps0} | {r.duration:.3g} | "
                         f"{r.activation} | {r.direction} | {r.error[:200]} |")
    else:
        lines.append("none")
    lines += ["", "## Figures", ""] + [f"![{f}]({f})" for f in figs]
    with open(os.path.join(out_dir, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    return figs
