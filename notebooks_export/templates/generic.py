# Every numeric column of this CSV against its first column (or the row number when the
# first column is not numeric).
df = read_results_csv({{CSV}})
display(df.head(10))
first = df.columns[0]
x = df[first] if pd.api.types.is_numeric_dtype(df[first]) else pd.Series(range(len(df)), name="row")
columns = numeric_columns(df, exclude=[first])[:12]
if columns:
    fig, axs = panel_grid(len(columns))
    for ax, c in zip(axs, columns):
        ax.plot(x, df[c], "o-" if len(df) <= 60 else "-", ms=3, lw=1.0)
        ax.set_xlabel(x.name)
        ax.set_ylabel(c)
    fig.suptitle({{CSV}})
    fig.tight_layout()
    plt.show()
else:
    print({{CSV}}, ": no numeric column to plot")
