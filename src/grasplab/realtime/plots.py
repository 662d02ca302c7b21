"""Figures of paper 002 §7.1 drawn from the studies' result files (never by hand)."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from grasplab.atomic import write_bytes_atomic
from grasplab.experiments.schema import ResultFile
from grasplab.realtime import fits


def _save(fig, path: Path) -> Path:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    write_bytes_atomic(path, buffer.getvalue())
    return path


def completion_time_plots(result: ResultFile, out_dir: Path, stem: str) -> list[Path]:
    """Fig. 17 (boxplots of RMS per completion time), Fig. 18 (error along the trip),
    Fig. 19 / Table 2 (the five fits)."""
    from matplotlib.figure import Figure

    trials = [t for t in result.trials if "rms_error" in t.metrics]
    times = sorted({t.condition["completion_time"] for t in trials})
    rms = [[t.metrics["rms_error"] for t in trials if t.condition["completion_time"] == T] for T in times]
    fig = Figure(figsize=(7, 3.6), layout="constrained")
    ax = fig.add_subplot()
    ax.boxplot(rms, tick_labels=[f"{T:g}" for T in times])
    ax.set_xlabel("completion time (s)")
    ax.set_ylabel("RMS trajectory error (m)")
    ax.set_title(f"{result.experiment}: RMS error per completion time (seed {result.seed})")
    paths = [_save(fig, out_dir / f"{stem}-boxplot.png")]

    fig = Figure(figsize=(7, 3.6), layout="constrained")
    ax = fig.add_subplot()
    for T in times:
        profiles = np.array([t.metrics["error_profile"] for t in trials
                             if t.condition["completion_time"] == T])
        ax.plot(np.linspace(0, 100, profiles.shape[1]), profiles.mean(axis=0), label=f"{T:g} s")
    ax.set_xlabel("trajectory completion (%)")
    ax.set_ylabel("error to the ideal (m)")
    ax.legend(fontsize="small", ncol=3)
    ax.set_title("error along the one-way trip (mean over trials)")
    paths.append(_save(fig, out_dir / f"{stem}-profiles.png"))

    fig = Figure(figsize=(7, 4), layout="constrained")
    ax = fig.add_subplot()
    x = np.array([t.condition["completion_time"] for t in trials])
    y = np.array([t.metrics["rms_error"] for t in trials])
    ax.plot(x, y, "k.", label="trials")
    grid = np.linspace(min(times), fits.PREDICT_AT_S, 200)
    models = {"Power (2 terms)": fits.power2, "Weibull": fits.weibull,
              "Rational (degree 5)": fits.rational5, "Gaussian (2 terms)": fits.gauss2}
    for f in result.summary.get("metrics", {}).get("fits", []):
        c = f["coefficients"]
        curve = np.polyval(c, grid) if f["model"].startswith("Polynomial") else models[f["model"]](grid, *c)
        ax.plot(grid, curve, label=f"{f['model']} (RMSE {f['rmse']:.4f})")
    ax.axvline(fits.PREDICT_AT_S, color="gray", ls=":")
    ax.set_xlabel("completion time (s)")
    ax.set_ylabel("RMS trajectory error (m)")
    ax.legend(fontsize="x-small")
    ax.set_title("Table 2 fits, extrapolated to 9 s")
    paths.append(_save(fig, out_dir / f"{stem}-fits.png"))
    return paths


def latency_plots(result: ResultFile, out_dir: Path, stem: str) -> list[Path]:
    """Fig. 20: x, y, z against time per latency (actual and ideal), and the error."""
    from matplotlib.figure import Figure

    trials = [t for t in result.trials if "actual" in t.metrics and t.condition["repeat"] == 1]
    links = sorted({t.condition["link"] for t in trials})
    fig = Figure(figsize=(11, 2.6 * len(links)), layout="constrained")
    axes = fig.subplots(len(links), 4, squeeze=False)
    for row, link in enumerate(links):
        for t in sorted((t for t in trials if t.condition["link"] == link),
                        key=lambda t: t.condition["latency_ms"]):
            time = np.array(t.metrics["t"])
            actual, ideal = np.array(t.metrics["actual"]), np.array(t.metrics["ideal"])
            label = f"{t.condition['latency_ms']:g} ms"
            for k in range(3):
                axes[row, k].plot(time, actual[:, k], label=label)
                axes[row, k].plot(time, ideal[:, k], color="k", lw=0.6, ls="--")
            axes[row, 3].plot(time, np.linalg.norm(actual - ideal, axis=1), label=label)
        for k, name in enumerate(("x (m)", "y (m)", "z (m)", "error (m)")):
            axes[row, k].set_title(f"{link} link: {name}", fontsize="small")
            axes[row, k].set_xlabel("time (s)", fontsize="small")
        axes[row, 3].legend(fontsize="x-small")
    paths = [_save(fig, out_dir / f"{stem}-curves.png")]
    return paths


def training_effort_plots(result: ResultFile, out_dir: Path, stem: str) -> list[Path]:
    """Fig. 21: best normalised fitness (a–d) and test success rate (e–h) against training time."""
    from matplotlib.figure import Figure

    trials = [t for t in result.trials if "entries" in t.metrics]
    fig = Figure(figsize=(3.2 * max(1, len(trials)), 5.6), layout="constrained")
    axes = fig.subplots(2, max(1, len(trials)), squeeze=False)
    for col, t in enumerate(trials):
        h, rows = t.metrics["history"], t.metrics["entries"]
        x = [r["training_s"] for r in rows]
        top, bottom = axes[0, col], axes[1, col]
        top.plot(h["elapsed_s"], h["best_normalised"], ".", color="0.7", ms=3, label="generation's best")
        top.plot(x, [r["best_normalised"] for r in rows], "o-", color="C0", ms=4,
                 label="ladder entry (its window's best)")
        top.set_ylim(0, 1)
        top.set_title(f"({chr(97 + col)}) {t.condition['object']}: training", fontsize="small")
        rate = np.array([r["success_rate"] for r in rows])
        ci = np.array([r["success_ci95"] for r in rows])
        bottom.errorbar(x, 100 * rate, yerr=100 * np.abs(ci.T - rate), fmt="o-", color="C1", ms=4, capsize=2)
        bottom.set_ylim(0, 100)
        bottom.set_title(f"({chr(97 + len(trials) + col)}) {t.condition['object']}: "
                         f"{rows[0]['tests']} tests per network", fontsize="small")
        bottom.set_xlabel("training time (s)")
    axes[0, 0].set_ylabel("best normalised fitness")
    axes[0, 0].legend(fontsize="x-small", loc="lower right")
    axes[1, 0].set_ylabel("test success at novel positions (%)")
    return [_save(fig, out_dir / f"{stem}.png")]


def write_study_plots(result: ResultFile, out_dir: str | Path) -> list[Path]:
    out_dir = Path(out_dir)
    stem = result.experiment
    if result.experiment == "tradeoff-completion-time":
        return completion_time_plots(result, out_dir, stem)
    if result.experiment == "tradeoff-latency":
        return latency_plots(result, out_dir, stem)
    if result.experiment == "tradeoff-training-effort":
        return training_effort_plots(result, out_dir, stem)
    if result.experiment == "tradeoff-surface":
        from grasplab.realtime.surface import surface_plot  # the study module loads the simulator

        return [surface_plot(result, out_dir / f"{stem}.png")]
    return []
