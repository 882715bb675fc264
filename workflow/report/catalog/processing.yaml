# Report catalog of the measurement-processing stage (workflow/rules/processing.smk). Files relative to reports/.
# Measured figures from the raw logs of the campaign, with the XHG model beside them as in the thesis.
# Figures 4.7, 4.8, 4.10 and Table 4.1 also exist model-only (model.yaml); the measured versions carry "_experiment".
- id: fig_2_5
  title: Hot-wire calibration by screen rotation (§2.4.1)
  caption: >-
    Pitot velocities aligned with the hot-wires by rotating the screen (5 deg and 17.5 deg steps, four positions,
    three flow coefficients: 24 points per wire) against the wire voltage normalised to the reference
    temperature, and the fitted King's law E^2 = A + B U^n per wire (n fitted, started from the linear n = 1/2
    fit); max velocity error in each title. Excluded wires are marked. Table: tables/hotwire_calibration.csv.
  files: [figures/fig_2_5.png, figures/fig_2_5.svg, tables/hotwire_calibration.csv]
- id: fig_4_1
  title: Static pressure at x = x_m, 1.9 dynamic head distortion
  caption: >-
    Upstream casing static pressure (mean subtracted) around the annulus from Scanivalve scans with the screen
    rotated, against the XHG model at the same flow. Dotted: the screen's nominal 120-240 deg sector.
  files: [figures/fig_4_1.png, figures/fig_4_1.svg]
- id: fig_4_2
  title: Steady velocity profile at x = x_m
  caption: Flow coefficient from the total-static Pitot probes (screen rotated) and the XHG model.
  files: [figures/fig_4_2.png, figures/fig_4_2.svg]
- id: fig_4_3
  title: Total and static pressures
  caption: >-
    Pitot total pressure, static pressure at x_m and the exit static pressure p_s4 (mean subtracted) around the
    annulus; lines: XHG total and static pressure.
  files: [figures/fig_4_3.png, figures/fig_4_3.svg]
- id: fig_4_6
  title: Computation of tangential velocity
  caption: >-
    Top: irrotational part of the axial velocity, phi(x_m) - phi_far (far-upstream velocity from the total
    pressure behind the screen). Bottom: tangential velocity of that potential field (harmonic conjugate),
    measured and XHG through the same procedure.
  files: [figures/fig_4_6.png, figures/fig_4_6.svg]
- id: fig_4_7_experiment
  title: Compressor performance line, 0.8 dynamic head distortion (measured)
  caption: >-
    Total-to-static pressure rise (exit static minus area-averaged Pitot total) vs orifice flow coefficient from
    the steady runs, XHG (area-averaged inlet p_t) and the axisymmetric characteristic.
  files: [figures/fig_4_7_experiment.png, figures/fig_4_7_experiment.svg]
- id: fig_4_8_experiment
  title: Compressor performance line, 1.9 dynamic head distortion (measured)
  caption: As Fig. 4.7 for the 1.9 dynamic head distortion.
  files: [figures/fig_4_8_experiment.png, figures/fig_4_8_experiment.svg]
- id: table_4_1_experiment
  title: Open-loop stalling flow coefficients, experiment and XHG model
  caption: >-
    Experiment: mean flow coefficient from the hot-wires over the last 20 rotor revolutions held stable before
    stall onset (spirit of §2.4.2: lowest flow held stable), per stall run, averaged per distortion/controller;
    XHG: model stall point. Percentages relative to the uniform-flow value of each column.
  files: [tables/table_4_1_experiment.csv, tables/table_4_1_experiment.md]
- id: fig_4_10_experiment
  title: Velocity perturbations and envelope around the annulus (model and measured)
  caption: >-
    Five wave forms over one period and the envelope of the XHG first mode near the stall point; dots: RMS
    perturbation per hot-wire before stall (normalised).
  files: [figures/fig_4_10_experiment.png, figures/fig_4_10_experiment.svg]
- id: fig_4_12
  title: Circumferential velocity perturbations prior to stall
  caption: >-
    Flow-coefficient perturbation of each hot-wire (offset by its angle) vs tau, origin where a wire first
    exceeds the stall limit; dashed: the least-squares phase speed of harmonic 1.
  files: [figures/fig_4_12.png, figures/fig_4_12.svg]
- id: fig_4_13
  title: Standard deviation of the perturbations for dphi > 0 and dphi < 0
  caption: >-
    STD of positive and negative perturbations per hot-wire before stall; dashed: XHG first-mode envelope (scaled).
  files: [figures/fig_4_13.png, figures/fig_4_13.svg]
- id: fig_4_14
  title: Magnitudes and phases of the harmonics before stall
  caption: >-
    |delta phi_n| scaled by e^{+n|x_m|} to the compressor face (top) and unwrapped phases (bottom); phase speeds
    by least squares over -15 < tau < -5 (legend).
  files: [figures/fig_4_14.png, figures/fig_4_14.svg]
- id: fig_4_15
  title: PSDs of the complex harmonics, 1.9 dynamic head distortion
  caption: >-
    Two-sided Welch PSDs (Hann) of delta phi_0..3 at x_m, frequency in rotor frequencies from the measured
    rotor speed; positive (co-rotating) solid, negative dashed.
  files: [figures/fig_4_15.png, figures/fig_4_15.svg]
- id: fig_4_16
  title: Uniform flow PSDs of the complex harmonics
  caption: As Fig. 4.15, uniform inlet flow.
  files: [figures/fig_4_16.png, figures/fig_4_16.svg]
- id: fig_4_17
  title: Experimental and analytical PSDs, 1.9 dynamic head distortion
  caption: >-
    Measured PSD of delta phi_1 and the XHG PSD for white far-upstream total-pressure noise dp_t1 (intensity
    unknown: scaled to the measurement over 0.05-0.3 omega_r); dashed: -20 dB/decade.
  files: [figures/fig_4_17.png, figures/fig_4_17.svg]
- id: fig_4_18
  title: Transfer functions g00, g01, g10, g11 (phi near 0.5, 1.9 dynamic head)
  caption: >-
    Sine-correlation transfer functions (dots with one-STD bars, Eq. C.13) from AGV harmonic q to flow harmonic p
    at x_m, anti-alias filter removed, and the XHG model (solid); dashed: uniform-flow experiment on the
    diagonal. Negative frequency = counter-rotating excitation.
  files: [figures/fig_4_18.png, figures/fig_4_18.svg]
- id: fig_4_19
  title: Transfer functions g02, g03, g12, g13
  caption: As Fig. 4.18.
  files: [figures/fig_4_19.png, figures/fig_4_19.svg]
- id: fig_4_20
  title: Transfer functions g20, g21, g30, g31
  caption: As Fig. 4.18.
  files: [figures/fig_4_20.png, figures/fig_4_20.svg]
- id: fig_4_21
  title: Transfer functions g22, g23, g32, g33
  caption: As Fig. 4.18.
  files: [figures/fig_4_21.png, figures/fig_4_21.svg]
- id: fig_4_23
  title: g00 at the measured operating points
  caption: >-
    Magnitude and phase at each operating point of the main distortion (rows, decreasing flow: stall + 17 %,
    + 7 %), and as the bottom row the closed-loop point (stall - 0.4 %, open-loop unstable) where the plant is
    estimated by the indirect method G = G2 G1^-1 from complete reference sets (Eqs. C.14-C.27; only those
    frequencies are shown). Dots: experiment with one-STD bars; solid: XHG model of the open-loop plant.
  files: [figures/fig_4_23.png, figures/fig_4_23.svg]
- id: fig_4_24
  title: g11 at the measured operating points
  caption: As Fig. 4.23 for g11.
  files: [figures/fig_4_24.png, figures/fig_4_24.svg]
- id: fig_4_25
  title: g22 at the measured operating points
  caption: As Fig. 4.23 for g22.
  files: [figures/fig_4_25.png, figures/fig_4_25.svg]
- id: fig_4_26
  title: g33 at the measured operating points
  caption: As Fig. 4.23 for g33.
  files: [figures/fig_4_26.png, figures/fig_4_26.svg]
- id: fig_5_3
  title: Closed-loop PSDs, DF controller
  caption: >-
    PSDs of delta phi_0..3 under DF control (solid/dashed: +/- frequency); dotted: open loop (Fig. 4.15).
  files: [figures/fig_5_3.png, figures/fig_5_3.svg]
- id: fig_5_4
  title: Difference between PSD magnitudes for HF and DF controllers
  caption: Delta|PSD_n| = |PSD_n^HF| - |PSD_n^DF| in dB (Eq. 5.9); positive = DF attenuates more.
  files: [figures/fig_5_4.png, figures/fig_5_4.svg]
- id: fig_5_6
  title: Magnitudes of transfer functions, uniform flow
  caption: >-
    Thesis Fig. 5.6 / §5.4: the full 4x4 uniform-flow G (every input harmonic 0..3, counter- and co-rotating: negative
    and positive frequencies) near the model's uniform stall point (phi_stall + 1 %; the thesis's 0.460 is its measured
    stall point) and at phi = 0.470, dots with one-STD bars, the XHG model as lines. The model predicts no coupling in
    uniform flow (off-diagonal g_pq = 0, "model: 0"). The simulated runs carry the second-order term of psi (Eq. 5.10,
    simulation.forced_second_order), with responses capped (max_response) because larger ones stall the model; the
    lines under the panels give, for these sets and their amplitude variants (x0.5, x2), the largest diagonal and
    off-diagonal |g| in dB and the off-diagonal |g|/STD (0.83 = a zero response measured with noise). In uniform flow
    the term is rotationally symmetric and cannot couple harmonics at the excitation frequency: the off-diagonal
    points are noise at both flows and amplitudes, unlike the thesis, where coupling peaked at the first mode at
    0.460 and was gone at 0.470.
  files: [figures/fig_5_6.png, figures/fig_5_6.svg]
- id: fig_C_4
  title: FIR filter transfer functions of the correlator
  caption: >-
    2|h_r| (top) and 2|h_i| (bottom) of the sine correlator seen as FIR filters for k = 10 and 40 integration
    periods, +-10 % around omega_0; dotted: side-lobe envelopes 2/(pi k |1 - (w/w0)^2|); bandwidth 2/k.
  files: [figures/fig_C_4.png, figures/fig_C_4.svg]
- id: data_quality
  chapter: "campaign"
  title: Data quality of every run of the campaign
  caption: >-
    One row per run of the run sheet (none dropped): status ok / flagged / UNUSABLE, dead wires, and every flag
    raised by ingest (plausibility checks against the rig description and physics, ADC saturation, clock
    alignment) and processing (velocities outside the calibrated range). Unusable runs are listed first.
  files: [tables/data_quality.md, tables/data_quality.csv]
- id: processing_recovery
  chapter: "campaign"
  title: Measurement processing — ground-truth recovery (simulated campaigns)
  caption: >-
    King's-law velocity error, first-mode frequency from the PSD, transfer-function points within their
    reported STDs of the truth, closed-loop direct vs indirect estimates. The only product that reads data/truth.
  files: [processing/recovery.html, processing/recovery.json]
  campaign_kinds: [simulated]
- id: table_4_2_snr
  title: Signal-to-noise ratios of the harmonics (§4.2.2)
  caption: >-
    SNR per complex harmonic (linear and dB) of the runs shown in Figs 4.15, 4.16, 5.3, 5.4: power above the
    running-median noise floor over the floor, within +-1.5 omega_r, bins near 1, 2, 3 omega_r excluded; and the
    first-mode frequency from the harmonic-1 PSD (empty where no peak stands 1.5x above the floor).
  files: [tables/snr_harmonics.csv, tables/snr_harmonics.md]
