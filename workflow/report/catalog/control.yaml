# Report catalog of the control stage (workflow/rules/control.smk). Files are relative to reports/.
# Everything is the model's closed loop (analysis.control): XHG plant + AGV servos + anti-alias filters + one
# sample of computation delay at the DAQ rate, exact sampled-data loop.
- id: table_5_1
  title: Gains and spatial phases of the HF, HFC and DF controllers
  caption: >-
    Table 5.1 from the rig file (control.controllers, the same gains the simulator uses), gains in AGV radians per
    unit flow coefficient at the sensor station, phases in degrees (Eq. 5.1 convention, gamma_n = k e^{+i n beta}
    phi_n). Extra rows: the errata's variants (HFC with k21 at 135 deg as section 5.3.2 quotes; DF with
    beta33 = 90 deg as Eq. 5.1 defines).
  files: [tables/table_5_1.csv, tables/table_5_1.md]
- id: table_5_2
  title: Stalling flow coefficients with control, model closed loop and thesis measurements
  caption: >-
    For every controller row and distortion: the model's closed-loop stall point (highest mean flow at which
    the least-stable closed-loop eigenvalue is neutral) and the percentage increase in stable range,
    100 (phi_open - phi) / phi_uniform, relative to the uniform-flow open-loop stall point as the thesis computes
    it (no-control row: the loss with distortion); beside them the thesis's measured values (Table 5.2,
    config/thesis_reference_ch5.yaml). LQG: designed on the basic model with a reduced slope (section 5.2.1),
    evaluated on the XHG loop; design numbers in data/control/table_5_2.json. Simulated rig (rig_stall): the
    processing stage's stall detection on the campaign's stall runs with that controller (throttle closed slowly,
    tables/stall_points_experiment.csv), rig_vs_model_pct its difference from the model; "not run" where the
    campaign has no such run (the gaps and their causes: docs/control.md).
  files: [tables/table_5_2.csv, tables/table_5_2.md, data/control/table_5_2.json]
- id: fig_5_2
  title: Closed-loop stall point against the offset of the distortion (LQG sensitivity)
  caption: >-
    Model closed-loop stall point versus the angle theta_o through which sensors and actuators are turned
    (= the screen turned by -theta_o; the rotated plant of Eqs. 5.7-5.8), 0.8 dynamic heads, controllers
    designed at theta_o = 0. LQG and HFC use the coupling between harmonics; HF and DF do not and must be flat
    (up to the aliasing of the discrete sensors and vanes). Dashed: the open-loop stall point.
  files: [figures/fig_5_2.png, figures/fig_5_2.svg, data/control/fig_5_2_offsets.csv]
- id: fig_5_5
  title: Root loci for the HF and DF controllers
  caption: >-
    Closed-loop eigenvalues of the model as the HF and DF gains go from 0 % (open loop, circles, numbered by
    mode) to 100 % (Table 5.1; x = HF, * = DF), 51 steps, at the operating point of the closed-loop runs
    (0.4 % below the 1.9 dynamic head open-loop stall point). Data in data/control/fig_5_5_root_locus.csv.
  files: [figures/fig_5_5.png, figures/fig_5_5.svg, data/control/fig_5_5_root_locus.csv]
- id: control_critical_amplitude
  chapter: "5"
  title: Critical initial amplitude with the second-order term of psi (section 5.4.1)
  caption: >-
    Smallest initial perturbation (least-stable mode shape) from which the homogeneous model with
    1/2 psi''(phi_s) dphi^2 added to the compressor pressure rise (Eq. 5.10) does not return, 0.8 dynamic heads at
    phi_stall + 1 %; as the peak |dphi(theta)| at the compressor face and as the first harmonic's magnitude, with
    the curvature of psi (as Eq. 5.10) and, for comparison, of psi_i. Thesis: 0.029.
  files: [tables/control_critical_amplitude.csv, tables/control_critical_amplitude.md]
- id: control_vane_limit
  chapter: "5"
  title: Closed-loop stall point with the vane deflections limited (section 5.4.1)
  caption: >-
    Highest mean flow at which the sampled-data loop with each vane's command clipped to the limit does not
    return from the least-stable mode with the given peak flow perturbation at the compressor face (0.03, about
    the critical amplitude of Eq. 5.10, and 0.1), against the limit (15 deg = the rig, 12 deg = 20 % less, and
    smaller), beside the linear closed-loop and open-loop stall points. Thesis: the limit is not the factor.
  files: [tables/control_vane_limit.csv, tables/control_vane_limit.md]
