# Viable-region map: one image over the initial states (h0, hd0) per combination of the
# other swept parameters (viable: green; not viable: red), then the minimum of h.
vm = read_results_csv({{CSV}})
H0, HD0 = "h0_m", "hd0_mps"

# The swept axes of run.json name the parameter columns; gains that follow from them
# (kp, kv with adaptive gains) are not separate panels.
AXIS_COLUMN = {"xi": "xi", "kp": "kp", "kv": "kv", "phi_p": "phi_p", "phi_v": "phi_v",
               "h_d": "h_d_m"}
if isinstance(run.get("axes"), dict):
    candidates = [AXIS_COLUMN[a] for a in run["axes"] if a in AXIS_COLUMN]
else:
    candidates = ["xi", "phi_p", "phi_v", "h_d_m"] + (["kp", "kv"] if run.get("gains") == "fixed" else [])
group_cols = [c for c in candidates if c in vm.columns and vm[c].nunique() > 1]

MAX_PANELS = 12
by = group_cols[0] if len(group_cols) == 1 else group_cols
groups = list(vm.groupby(by)) if group_cols else [((), vm)]
if len(groups) > MAX_PANELS:
    print(f"note: {len(groups)} combinations of {', '.join(group_cols)}; "
          f"showing the first only (filter vm to see the others)")
    groups = groups[:1]


def panel_title(key):
    if not group_cols:
        return "all points"
    key = key if isinstance(key, tuple) else (key,)
    return ", ".join(f"{c} = {v:g}" for c, v in zip(group_cols, key))


def map_image(ax, g, value, **style):
    grid = g.pivot_table(index=HD0, columns=H0, values=value, aggfunc="first")
    x, y = grid.columns.to_numpy(float), grid.index.to_numpy(float)
    dx = (x[1] - x[0]) / 2 if len(x) > 1 else 0.005
    dy = (y[1] - y[0]) / 2 if len(y) > 1 else 0.005
    data = np.ma.masked_invalid(grid.to_numpy(float))
    im = ax.imshow(data, origin="lower", aspect="auto",
                   extent=[x[0] - dx, x[-1] + dx, y[0] - dy, y[-1] + dy], **style)
    if "h0_nominal_m" in run and "hd0_nominal_mps" in run:
        ax.plot(run["h0_nominal_m"], run["hd0_nominal_mps"], "k*", ms=10, label="nominal activation")
    ax.set_xlabel("h0 [m]")
    ax.set_ylabel("hd0 [m/s]")
    return im, x, y, grid


from matplotlib.colors import ListedColormap, TwoSlopeNorm

fig, axs = panel_grid(len(groups))
for ax, (key, g) in zip(axs, groups):
    im, *_ = map_image(ax, g, "viable", cmap=ListedColormap(["#d62728", "#2ca02c"]), vmin=0, vmax=1)
    ax.set_title(f"viable ({g['viable'].mean():.0%}): {panel_title(key)}", fontsize=9)
fig.suptitle(f"Viable region over (h0, hd0), gains {run.get('gains', '?')}")
fig.tight_layout()
plt.show()

fig, axs = panel_grid(len(groups))
for ax, (key, g) in zip(axs, groups):
    values = g["min_h_m"].replace([np.inf, -np.inf], np.nan)
    lo, hi = np.nanmin(values), np.nanmax(values)
    norm = TwoSlopeNorm(0.0, lo, hi) if lo < 0.0 < hi else None
    im, x, y, grid = map_image(ax, g, "min_h_m", cmap="RdBu", norm=norm)
    if lo < 0.0 < hi and len(x) > 1 and len(y) > 1:
        ax.contour(x, y, grid.to_numpy(float), levels=[0.0], colors="k", linewidths=1)
    fig.colorbar(im, ax=ax, label="min h [m]")
    ax.set_title(f"minimum of h: {panel_title(key)}", fontsize=9)
fig.suptitle("Minimum of h along each trajectory (black line: min h = 0)")
fig.tight_layout()
plt.show()

summary = (vm.groupby(by)["viable"].agg(["count", "sum", "mean"]) if group_cols
           else vm["viable"].agg(["count", "sum", "mean"]).to_frame().T)
display(summary.rename(columns={"count": "points", "sum": "viable", "mean": "viable fraction"}))
