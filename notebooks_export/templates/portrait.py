# Phase portrait: the trajectories in the (h, hd) plane (green: viable, red: h goes below
# 0), with the eigen-directions of the linearised closed loop. The fast eigenvector
# bounds the viable region: starting on or above its line (h >= 0) keeps h >= 0.
pt = read_results_csv({{CSV}})
trajectories = read_results_csv({{TRAJECTORIES_CSV}}) if Path({{TRAJECTORIES_CSV}}).exists() else None
eig = read_results_csv({{EIGENVECTORS_CSV}}) if Path({{EIGENVECTORS_CSV}}).exists() else None

if trajectories is not None and "viable" in trajectories:
    viable = dict(zip(trajectories["traj"], trajectories["viable"].astype(bool)))
else:
    viable = (pt.groupby("traj")["h_m"].min() >= 0.0).to_dict()

fig, ax = plt.subplots(figsize=(8, 6))
for k, g in pt.groupby("traj"):
    color = "#2ca02c" if viable.get(k, True) else "#d62728"
    ax.plot(g["h_m"], g["hd_mps"], color=color, lw=0.9, alpha=0.8)
    ax.plot(g["h_m"].iloc[0], g["hd_mps"].iloc[0], "o", color=color, ms=3)
xlim, ylim = ax.get_xlim(), ax.get_ylim()
ax.axvline(0.0, color="k", lw=1.2, label="constraint h = 0")
if eig is not None:
    x = np.linspace(min(xlim[0], 0.0), xlim[1], 200)
    for _, row in eig.iterrows():
        if abs(row["h_m"]) < 1e-15:
            continue
        fast = str(row["direction"]) == "fast"
        ax.plot(x, row["hd_mps"] / row["h_m"] * x, "k-" if fast else "k--", lw=2.0 if fast else 1.0,
                label=f"{row['direction']} eigenvector, lambda = {row['lambda_1ps']:.3g} 1/s"
                      + (" (viable boundary)" if fast else ""))
ax.set_xlim(xlim)
ax.set_ylim(ylim)
ax.plot([], [], color="#2ca02c", label="viable trajectory")
ax.plot([], [], color="#d62728", label="not viable")
ax.set_xlabel("h [m]")
ax.set_ylabel("hd [m/s]")
gains = ", ".join(f"{k} = {run[k]:.4g}" for k in ("xi", "kp", "kv", "phi_p", "phi_v", "h_d_m")
                  if isinstance(run.get(k), (int, float)))
ax.set_title(f"Phase portrait ({gains})", fontsize=10)
ax.legend(fontsize=8, loc="best")
plt.show()

fig, axs = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
for k, g in pt.groupby("traj"):
    color = "#2ca02c" if viable.get(k, True) else "#d62728"
    for ax, col in zip(axs, ("h_m", "hd_mps", "hdd_mps2")):
        if col in g:
            ax.plot(g["t_s"], g[col], color=color, lw=0.7, alpha=0.7)
axs[0].axhline(0.0, color="k", lw=1.0)
for ax, label in zip(axs, ("h [m]", "hd [m/s]", "hdd [m/s^2]")):
    ax.set_ylabel(label)
axs[-1].set_xlabel("t [s]")
fig.suptitle("Trajectories over time")
fig.tight_layout()
plt.show()

if trajectories is not None:
    display(trajectories)
