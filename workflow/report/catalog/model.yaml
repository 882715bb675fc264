# Report catalog of the model stage (workflow/rules/model.smk). Files are relative to reports/.
# Every figure is computed from the extended Hynes-Greitzer model alone (config/config.yaml, section model).
- id: fig_3_2
  title: Three-stage compressor pressure rise characteristics
  caption: >-
    Total-to-static psi and isentropic psi_i pressure rise (top) and the AGV sensitivity d psi / d gamma per
    radian (bottom) versus flow coefficient phi, Table 3.2 polynomials. Shaded: the range 0.42 < phi < 0.70
    over which Haynes measured the characteristic; dashed: extrapolation.
  files: [figures/fig_3_2.png, figures/fig_3_2.svg]
- id: fig_3_3
  title: Eigenvalues of the marginally stable system, 1.9 dynamic head distortion
  caption: >-
    Eigenvalues of A with |lambda| < 1.5 rotor frequencies at the model stall point (120 deg, 1.9 dynamic
    heads), both members of each conjugate pair; the numbers 0-3 to the left are the mode numbers of
    section 3.6 (positive imaginary part = co-rotating wave). Same figure as Fig. 4.9.
  files: [figures/fig_3_3.png, figures/fig_3_3.svg]
- id: fig_3_4
  title: Mode shapes and harmonic contribution, 1.9 dynamic head distortion
  caption: >-
    The four dominant modes at neutral stability. Left: mode shape delta phi(theta) at the compressor face from
    the eigenvector (solid real, dashed imaginary part; largest harmonic or plenum pressure normalised to 1,
    phase so that the largest flow coefficient is real). Right: relative strength of the plenum pressure
    perturbation (p) and of harmonics 0, 1, 2, ... Shaded: the distorted sector 120-240 deg.
  files: [figures/fig_3_4.png, figures/fig_3_4.svg]
- id: fig_3_5
  title: Mode shapes and harmonic contribution, 0.8 dynamic head distortion
  caption: As Fig. 3.4 at the 0.8 dynamic head stall point; weaker coupling between harmonics.
  files: [figures/fig_3_5.png, figures/fig_3_5.svg]
- id: fig_3_6
  title: Mode shapes and harmonic contribution, uniform flow
  caption: As Fig. 3.4 at the uniform-flow stall point; each mode is a single pure harmonic.
  files: [figures/fig_3_6.png, figures/fig_3_6.svg]
- id: fig_3_7
  title: Effect of distortion extent on the most unstable pole and dominant zero
  caption: >-
    Real part of the least-stable non-trivial eigenvalue and of the dominant zero of g_11 (tracked from the
    uniform-flow zero near 1 omega_r) versus the extent of a 1.9 dynamic head square distortion at
    phi = 0.465; extent 0 is uniform flow, 360 deg a uniform total-pressure drop. Shaded: extents where the
    compressor is unstable. Data in data/model/fig_3_7_extent_sweep.csv.
  files: [figures/fig_3_7.png, figures/fig_3_7.svg, data/model/fig_3_7_extent_sweep.csv]
- id: fig_3_8
  title: Real part of dominant zeros versus flow coefficient
  caption: >-
    Dominant zero of g_11 (seeded in the configured band around 1 omega_r, then tracked) for uniform flow and
    the 0.8 and 1.9 dynamic head 120 deg distortions; positive real part = non-minimum phase. Dotted
    vertical lines: model stall points. Data in data/model/fig_3_8_zero_sweep.csv.
  files: [figures/fig_3_8.png, figures/fig_3_8.svg, data/model/fig_3_8_zero_sweep.csv]
- id: fig_4_7
  title: Compressor performance line for 0.8 dynamic head distortion (model)
  caption: >-
    XHG speed line: plenum static minus area- (solid) and mass-averaged (dashed) inlet total pressure versus
    mean flow, uniform flow for reference; dotted below the stall point (triangles), dots at the peak pressure
    rise of the stable branch. Model curves only; measured points are added by the processing stage.
  files: [figures/fig_4_7.png, figures/fig_4_7.svg, data/model/speed_lines.csv]
- id: fig_4_8
  title: Compressor performance line for 1.9 dynamic head distortion (model)
  caption: As Fig. 4.7 for the 1.9 dynamic head distortion.
  files: [figures/fig_4_8.png, figures/fig_4_8.svg, data/model/speed_lines.csv]
- id: fig_4_9
  title: Eigenvalues of the marginally stable system, 1.9 dynamic head distortion
  caption: Same as Fig. 3.3 (the thesis repeats the figure in section 4.2.1); lambda_0..lambda_3 are listed in the figure.
  files: [figures/fig_4_9.png, figures/fig_4_9.svg]
- id: fig_4_10
  title: Velocity perturbations and envelope around the annulus, 1.9 dynamic head distortion
  caption: >-
    The neutral first mode alone (Eq. 4.7): five snapshots equally spaced over one period and the envelope,
    flow at the hot-wire station x_m = -0.6 (harmonic n decayed by exp(n x_m)), normalised to a maximum
    envelope of 1. Shaded: the distorted sector.
  files: [figures/fig_4_10.png, figures/fig_4_10.svg]
- id: fig_4_11
  title: Slope around the annulus, 1.9 dynamic head distortion
  caption: >-
    Local slope d psi / d phi of the total-to-static characteristic at the steady compressor-face flow
    phi_s(theta), at the neutral-stability point; dashed (right axis): the first-mode envelope of Fig. 4.10.
  files: [figures/fig_4_11.png, figures/fig_4_11.svg]
- id: fig_5_1
  title: Poles and transmission zeros at phi_stall - 1 %
  caption: >-
    Eigenvalues (x) and invariant zeros (o) of the real system from AGV harmonics 0-3 to measured flow
    harmonics 0-3, 1.9 dynamic heads, 32 steady / 16 perturbation harmonics, at 0.99 phi_stall. Dashed
    semicircles: radii 2 and 3 rotor frequencies. Data in data/model/fig_5_1_poles_zeros.csv.
  files: [figures/fig_5_1.png, figures/fig_5_1.svg, data/model/fig_5_1_poles_zeros.csv]
- id: table_3_2
  title: Three-stage compressor model parameters
  caption: Read from the Compressor object (config/compressors/mit_three_stage.yaml); tau_f is the "tau_r" of the printed table (errata 6).
  files: [tables/table_3_2.csv, tables/table_3_2.md]
- id: table_4_1
  title: Open-loop stalling flow coefficients
  caption: >-
    Model column: XHG stall points computed by stallscope (percentages relative to the model's uniform-flow
    stall point). Experiment column: the measured values printed in thesis Table 4.1 (thesis values, not
    computed; percentages relative to 0.460).
  files: [tables/table_4_1.csv, tables/table_4_1.md, data/model/stall_points.json]
- id: table_peak_pressure_loss
  chapter: "4"
  title: Loss of peak pressure rise and increase of stalling flow with distortion (section 4.1.2)
  caption: >-
    Peak pressure rise on the stable branch of the model speed lines with the inlet total pressure area- and
    mass-averaged, and its loss relative to uniform flow (thesis XHG: 1.6 % and 4.4 %).
  files: [tables/peak_pressure_loss.csv, tables/peak_pressure_loss.md]
- id: thesis_comparison
  chapter: "6"
  title: Thesis versus stallscope
  caption: >-
    Table 4.1 XHG stall points, the eigenvalues lambda_0..lambda_3 of section 4.2.1 and other model numbers
    quoted in the thesis text, next to the stallscope values; difference = stallscope - thesis. Thesis numbers
    from config/thesis_reference.yaml (reference data only).
  files: [tables/thesis_comparison.csv, tables/thesis_comparison.md]
- id: table_model_interpretation_choices
  chapter: "3"
  title: Interpretation choices and their effect on Table 4.1 and the section 4.2.1 eigenvalues
  caption: >-
    Stall points (uniform, 0.8, 1.9 dynamic heads) and the dominant eigenvalues at neutral stability (1.9 dynamic
    heads) for each open choice of the thesis model: dynamic-head reference flow (Eq. 2.2), the dropped tau_r
    perturbation (Eq. 3.63), lagged vs quasi-steady steady losses, harmonic counts, and the basic model.
  files: [tables/model_interpretation_choices.csv, tables/model_interpretation_choices.md]
- id: table_model_harmonic_convergence
  chapter: "3"
  title: Convergence with the number of harmonics (section 3.3.3)
  caption: >-
    Dominant eigenvalues at phi = 0.47 and the stall point, 1.9 dynamic heads, for increasing steady /
    perturbation harmonic counts; errors relative to the finest count.
  files: [tables/model_harmonic_convergence.csv, tables/model_harmonic_convergence.md]
