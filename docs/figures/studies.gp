# Figures of docs/studies.md from the default job's results (scripts/run):
#   gnuplot -e "dir='results/default'; out='docs/figures'" docs/figures/studies.gp
if (!exists("dir")) dir = 'results/default'
if (!exists("out")) out = 'docs/figures'
set datafile separator ','
set terminal pngcairo size 900,900 font ',10'
set grid
set key bottom right

# 1. arm_collision: closest true distance of the checked links to the sphere, every formulation.
set output out.'/arm_collision_distance.png'
set multiplot layout 2,1 title 'arm\_collision (odilab arm7, position servo, no noise): closest link-obstacle distance'
set xlabel 't [s]'
set ylabel 'distance [mm]'
plot for [f in 'adaptive damper viability cbf'] dir.'/arm_collision/'.f.'/simulation.csv' \
     using 't_s':(1000*(column('collision_min_h_true_m')+0.06)) with lines lw 2 title f, \
     60 with lines dt 2 lc 'black' title 'delta\_min'
set title 'the same with encoder noise 1e-4 rad, zoom on delta\_min = 60 mm'
set yrange [59.2:64]
plot for [f in 'adaptive damper viability cbf'] dir.'/arm_collision_noisy/'.f.'/simulation.csv' \
     using 't_s':(1000*(column('collision_min_h_true_m')+0.06)) with lines lw 2 title f, \
     60 with lines dt 2 lc 'black' title 'delta\_min'
unset multiplot
unset yrange
unset title

# 2. arm_collision: the elbow's joint-bound margin.
set output out.'/arm_collision_joint.png'
set terminal pngcairo size 900,450 font ',10'
set title 'arm\_collision: smallest joint-bound margin (no noise)'
set ylabel 'margin [rad]'
set yrange [-0.01:0.3]
plot for [f in 'adaptive damper viability cbf'] dir.'/arm_collision/'.f.'/simulation.csv' \
     using 't_s':'joint_position_min_h_true_rad' with lines lw 2 title f, \
     0 with lines dt 2 lc 'black' notitle
unset yrange
unset title

# 3. arm_velocity_bound: approach-speed margin n'(v_b - v_a) - v_bound, gamma = 10 vs 1/dt.
set output out.'/arm_velocity_bound.png'
set terminal pngcairo size 900,600 font ',10'
set title 'arm\_velocity\_bound (noise 1e-4 rad, efforts x 0.4): velocity margin of the approach rows'
set ylabel 'n^T(v_b - v_a) - v_{bound} [m/s]'
set yrange [-0.15:0.2]
set xrange [0:2]
set key top right
plot dir.'/arm_velocity_bound/gamma_10/simulation.csv' using 't_s':'approach_min_h_true_mps' \
       with lines lw 2 title 'gamma = 10', \
     dir.'/arm_velocity_bound/gamma_200/simulation.csv' using 't_s':'approach_min_h_true_mps' \
       with lines lw 1 title 'gamma = 200 = 1/dt', \
     dir.'/arm_velocity_bound/gamma_200/simulation.csv' \
       using 't_s':(stringcolumn('qp_status') eq 'Optimal' ? 1/0 : -0.14) with points pt 7 ps 0.4 \
       title 'gamma = 200: QP not solved', \
     0 with lines dt 2 lc 'black' notitle
