# Report catalog of the rig-simulator stage (workflow/rules/simulate.smk). Files are relative to reports/.
# Drawn from the rig description config/rigs/mit_three_stage.yaml and the model's distortions.
- id: fig_2_3
  title: Distortion magnitude and extent
  caption: >-
    Inlet total-pressure deficit of the two square screens in inlet dynamic heads (Eq. 2.1), 0.8 and 1.9
    dynamic heads over a 120 deg sector centred at 180 deg (screen angle 0); theta positive with the rotor.
  files: [figures/fig_2_3.png, figures/fig_2_3.svg]
- id: fig_2_4
  title: Sensor locations
  caption: >-
    Around the annulus: 16 hot-wires (22.5 deg), 8 total-static Pitot probes 5 deg from every other
    hot-wire, 8 upstream and 8 downstream casing static taps, 12 AGVs, the 2 Pitot probes behind the
    screen and the 1.9-dynamic-head screen sector. Along the axis: screen, measurement station x_m = -0.6,
    IGV/AGVs, compressor face. Angles the thesis does not give are choices of the rig description.
  files: [figures/fig_2_4.png, figures/fig_2_4.svg]
- id: table_2_1
  title: MIT three-stage axial compressor design parameters
  caption: From the rig description (thesis Table 2.1).
  files: [tables/table_2_1.csv, tables/table_2_1.md]
- id: table_2_2
  title: MIT three-stage axial compressor blade-row parameters
  caption: From the rig description (thesis Table 2.2); gap rows give the axial gap in the chord column.
  files: [tables/table_2_2.csv, tables/table_2_2.md]
