ts = read_results_csv({{CSV}})
plot_time_series(ts, {{CSV}})
