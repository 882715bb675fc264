# Numbers printed in thesis Chapter 5, used ONLY as comparison columns and test expectations (never by a code
# path that computes a result).
table_5_2:                      # Table 5.2, measured stalling flow coefficients
  No control: {d19: 0.480, d08: 0.462, d08_rotor1_8: 0.462}
  LQG: {d19: 0.475, d08: 0.455}
  HF: {d19: 0.475, d08: 0.452}
  HFC: {d08: 0.448}
  DF: {d19: 0.472, d08: 0.445}
  HF-8: {d08: 0.460}
  DF-8: {d08: 0.454, d08_rotor1_8: 0.450}
table_5_2_uniform_open_loop: 0.460     # the reference of every percentage
table_5_2_pct:                  # the percentages as printed
  No control: {d19: 4.3, d08: 0.4}
  LQG: {d19: 1.1, d08: 1.5}
  HF: {d19: 1.1, d08: 2.2}
  HFC: {d08: 3.0}
  DF: {d19: 1.7, d08: 3.7}
  HF-8: {d08: 0.4}
  DF-8: {d08: 1.7, d08_rotor1_8: 2.6}
critical_amplitude_5_4_1: 0.029        # section 5.4.1, 0.8 dynamic heads, phi_stall + 1 %
kalman_bandwidth_omega_r: [1.0, 2.0]   # section 5.2.1
lqg_controller_states: [8, 10]         # section 5.2.1
modes_within_3_omega_r: 15             # section 5.2.1 ("typically 15 modes")
