# Numbers printed in the thesis, used ONLY for the thesis-vs-stallscope comparison tables and as test
# expectations. Never read by a code path that computes a result.
table_4_1_xhg_stall:       # Table 4.1, XHG model row
  uniform: 0.460
  d08: 0.462
  d19: 0.469
table_4_1_experiment_stall:
  uniform: 0.460
  d08: 0.462
  d19: 0.480
eigenvalues_4_2_1:         # section 4.2.1, neutral stability, 1.9 dynamic heads
  lambda0: [-0.31, 0.46]
  lambda1: [-0.00, 0.38]
  lambda2: [-0.20, 0.85]
  lambda3: [-0.39, 1.35]
uniform_first_mode_measured: 0.28       # section 4.2.2, rotor frequencies
nonminimum_phase_crossing: {uniform: 0.464, d08: 0.467}   # section 3.7
dc60_at_stall: {d08: 0.53, d19: 1.31}   # section 2.2
fig_3_7_extent_deg:        # section 3.7, Fig. 3.7: phi = 0.465, 1.9 dynamic heads, most unstable pole vs extent
  unstable_from: 70
  unstable_to: 230
  most_unstable: 135
peak_pressure_loss_xhg_pct: {d08: 1.6, d19: 4.4}   # section 4.1.2, XHG model (experiment: 1.6 and 7.6)
stall_increase_pct_4_1_2: {d08: 0.4, d19: 2.0}     # section 4.1.2, XHG model (experiment: 0.4 and 4.3)
modes_within_2_omega_r_5_1: 5                      # section 5.2.1, Fig. 5.1 (phi_stall - 1 %, 1.9 dynamic heads)
nonminimum_phase_crossing_table_6_1: {d19: 0.486}  # Table 6.1 only; section 3.7 says "always NMP" over Fig 3.8's range, section 4.4 that the zero at phi = 0.5 is just left of the axis
