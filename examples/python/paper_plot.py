"""The paper's run from Python, plotted with matplotlib: the tracking errors against the
barrier ±b (the paper's Fig. 5) and the joint torques (Fig. 6).

    python -m pip install matplotlib
    python examples/python/paper_plot.py [out.png]"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import skinbot  # noqa: E402


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "paper-errors.png"
    r = skinbot.Scenario.paper().run()
    t, e1, tau = r.samples["t"], r.samples["e1"], r.samples["tau"]
    b = r.summary["barrier"]
    fig, axes = plt.subplots(2, 3, figsize=(12, 6), sharex=True)
    for i, axis in enumerate("xyz"):
        ax = axes[0][i]
        ax.plot(t, e1[:, i] * 1e3, lw=0.8)
        ax.axhline(b[i] * 1e3, color="r", ls="--", lw=0.8)
        ax.axhline(-b[i] * 1e3, color="r", ls="--", lw=0.8)
        ax.set_title(f"e1 {axis} (mm), ±b dashed")
        axes[1][i].plot(t, tau[:, i], lw=0.8)
        axes[1][i].set_title(f"τ{i + 1} (N·m)")
        axes[1][i].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"{out}: max |e1| = {abs(e1).max() * 1e3:.2f} mm, inside ±{b[0] * 1e3:.0f} mm")


if __name__ == "__main__":
    main()
