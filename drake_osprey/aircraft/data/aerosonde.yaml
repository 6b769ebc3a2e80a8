# The Aerosonde small UAV as tabulated in R. W. Beard and T. W. McLain, "Small Unmanned
# Aircraft: Theory and Practice", Princeton University Press, 2012, appendix E:
# mass, inertia, geometry, the propeller model of eq. (4.18)-(4.19) and the stability and
# control derivatives of chapter 4. SI units: kg, kg m^2, m, m^2, kg/m^3, rad, 1/rad.
# The actuator limits are not in the book's table (see actuator_limits below).
mass: 13.5            # kg
Jx: 0.8244            # kg m^2
Jy: 1.135             # kg m^2
Jz: 1.759             # kg m^2
Jxz: 0.1204           # kg m^2 (product of inertia, body x-z plane)
S: 0.55               # wing area, m^2
b: 2.8956             # wing span, m
c: 0.18994            # mean aerodynamic chord, m
S_prop: 0.2027        # propeller disc area, m^2
rho: 1.2682           # air density, kg/m^3 (constant: no altitude dependence)
k_motor: 80.0         # motor constant, m/s per unit throttle
k_T_p: 0.0            # propeller torque constant
k_Omega: 0.0          # propeller speed constant
C_prop: 1.0
gravity: 9.81         # m/s^2
# longitudinal derivatives (per rad; q, p, r terms per unit of the rate times length / 2 Va)
C_L_0: 0.28
C_L_alpha: 3.45
C_L_q: 0.0
C_L_delta_e: -0.36
C_D_0: 0.03
C_D_alpha: 0.30
C_D_q: 0.0
C_D_delta_e: 0.0
C_m_0: -0.02338
C_m_alpha: -0.38
C_m_q: -3.6
C_m_delta_e: -0.5
# lateral derivatives
C_Y_0: 0.0
C_Y_beta: -0.98
C_Y_p: 0.0
C_Y_r: 0.0
C_Y_delta_a: 0.0
C_Y_delta_r: -0.17
C_ell_0: 0.0
C_ell_beta: -0.12
C_ell_p: -0.26
C_ell_r: 0.14
C_ell_delta_a: 0.08
C_ell_delta_r: 0.105
C_n_0: 0.0
C_n_beta: 0.25
C_n_p: 0.022
C_n_r: -0.35
C_n_delta_a: 0.06
C_n_delta_r: -0.032
# Actuator limits: an assumption of this package (the book's table has none): control
# surfaces +-25 deg (0.4363 rad), 200 deg/s (3.49 rad/s); throttle in [0, 1], full range in
# 0.5 s (2 /s). Order: elevator, throttle, aileron, rudder.
actuator_limits:
  lower: [-0.4363, 0.0, -0.4363, -0.4363]     # elevator, throttle, aileron, rudder (rad, 1)
  upper: [0.4363, 1.0, 0.4363, 0.4363]
  rate: [3.49, 2.0, 3.49, 3.49]               # rad/s (200 deg/s), throttle 1/s
