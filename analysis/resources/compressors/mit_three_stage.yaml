# MIT three-stage low-speed compressor, thesis Table 3.2 (with the errata of shared/docs/thesis-errata.md:
# the loss time constant printed "tau_r = 1.5" is tau_f). Nondimensional unless a unit is named.
name: MIT three-stage compressor
wheel_speed_m_s: 72.0        # u_w, mean wheel speed
rotor_speed_rpm: 2400.0
mean_radius_m: 0.286
hub_to_tip_ratio: 0.88
tip_diameter_m: 0.610
geometry:
  mu_r: 0.6792   # rotor fluid inertia
  mu_s: 0.3335   # stator fluid inertia
  mu_i: 0.0709   # inlet guide vane fluid inertia
  mu_a: 0.2863   # AGV fluid inertia
  b_r: 0.1184    # mean rotor axial length
  b_s: 0.1079    # mean stator axial length
  l1: 2.9923     # upstream duct length
  l4: 1.5294     # downstream duct length
  b_G: 0.1631    # Greitzer B parameter
  x_m: -0.6      # hot-wire / static-tap axial station (x < 0 upstream)
losses:
  reaction: 0.75
  tau_f: 1.5
# Characteristics as polynomial coefficients in phi, highest power first (numpy.polyval order).
characteristics:
  psi: [-10.07, 9.4306, -1.1849]                      # total-to-static pressure rise
  psi_i: [-15.5341, 24.1238, -15.0262, 4.6951]        # isentropic (ideal) pressure rise
  dpsi_dgamma: [2.8880, -3.6550, 0.8251]              # per radian of AGV deflection
  measured_range: [0.42, 0.70]                        # flow range over which psi was measured (Haynes)
