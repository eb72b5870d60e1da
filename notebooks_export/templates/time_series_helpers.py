# Time series: h with the bound, hd and hdd against time (one panel each), and any other
# numeric column in a panel of its own.
def plot_time_series(df, name):
    t = "t_s" if "t_s" in df.columns else df.columns[0]
    groups = [c for c in ("traj", "case", "run") if c in df.columns and df[c].nunique() > 1]
    bounds = [c for c in df.columns if c.startswith("bound")]
    first = [c for c in ("h_m", "hd_mps", "hdd_mps2") if c in df.columns]
    rest = [c for c in numeric_columns(df, exclude=[t, *groups, *bounds, *first])]
    panels = (first + rest)[:8]
    if not panels:
        print(f"{name}: no numeric columns to plot")
        return
    fig, axs = plt.subplots(len(panels), 1, figsize=(8, 2.3 * len(panels) + 0.6), sharex=True, squeeze=False)
    axs = axs[:, 0]
    parts = list(df.groupby(groups[0])) if groups else [(None, df)]
    for key, g in parts[:20]:
        for ax, col in zip(axs, panels):
            ax.plot(g[t], g[col], lw=1.0, label=col if key is None else f"{groups[0]} {key}")
            if col == "h_m":
                for b in bounds:
                    ax.plot(g[t], g[b], "k--", lw=1.0, label=b if key is None else None)
    for ax, col in zip(axs, panels):
        ax.set_ylabel(col)
        if (col == "h_m" and bounds) or (groups and ax is axs[0]):
            ax.legend(fontsize=8, loc="best")
    axs[-1].set_xlabel(t)
    fig.suptitle(f"Time series: {name}")
    fig.tight_layout()
    plt.show()
