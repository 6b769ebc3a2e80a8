# The paper's controller flying the nonlinear 6-DOF Aerosonde (Beard and McLain 2012,
# appendix E; drake_osprey/aircraft/data/aerosonde.yaml), trimmed in level flight at 25 m/s
# and 100 m. Run: drake-osprey simulate --scenario <this file> --out DIR
# Units: m/s, rad, rad/s, s. Outputs, references and inputs are deviations from trim,
# except the applied inputs, which the controller's integral action brings to trim.
plant:
  kind: fixed_wing_6dof
  aircraft: ""                 # "": the shipped Aerosonde
  airspeed: 25.0               # m/s, level-flight trim
  altitude: 100.0              # m
  steady_wind: [0.0, 0.0, 0.0] # north, east, down, m/s
  gust_direction: [1.0, 0.0, 0.0]  # the 1-cos gust along the flight path (body x)
  turbulence: none             # Dryden: none, light, moderate, severe
  turbulence_seed: 0
  turbulence_sample_period: 0.01
  turbulence_intensity: 1.0    # the Dryden sigmas multiplied by this (a continuous scale)
  actuator_limits: true        # the aircraft file's deflection and rate limits
  actuator_time_constant: 0.02 # s, first-order actuator carrying the rate limits
  trim_feedforward: false      # the controller finds the trim inputs itself
model:
  # Drake's Linearize of the 6-DOF block at the trim above (drake_osprey.aircraft.linear),
  # x = [u, w, q, theta, v, p, r, phi] as deviations from trim; the gravity columns of
  # theta and phi are written as f1 terms a sin(x_j) (eq. 50), as the paper writes its
  # gravity. A test checks these rows against the code's linearization. The robust
  # controller uses only D of Lemma 1 on C B; the LQR baseline is designed on A, B, C.
  A:
    - [-0.51210299, 0.34009886, -2.0537456, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [-0.59550973, -2.2964196, 24.9155, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.045548205, -0.55257879, -0.49884998, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 1, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, -0.63292574, 2.0537456, -24.9155, 0.0]
    - [0.0, 0.0, 0.0, 0.0, -3.1826513, -11.576669, 5.1969987, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 3.3703254, -0.33524359, -6.9172124, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 1, 0.082428434, 0.0]
  B:
    - [-0.47750271, 40.819669, 0.0, 0.0]
    - [5.7929367, 0.0, 0.0, 0.0]
    - [-18.238581, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, -2.744831]
    - [0.0, 0.0, 65.042293, 79.505701]
    - [0.0, 0.0, 25.981043, -6.0401439]
    - [0.0, 0.0, 0.0, 0.0]
  C:
    - [0.0, 0.0, 1, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.99661999, 0.082149825, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 1, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1, 0.0]
  disturbance_terms:
    - {row: 0, state_index: 3, coefficient: -9.7768421}
    - {row: 1, state_index: 3, coefficient: -0.80588979}
    - {row: 4, state_index: 7, coefficient: 9.7768421}
  state_names: [u, w, q, theta, v, p, r, phi]
  input_names: [elevator, throttle, aileron, rudder]
  output_names: [pitch_rate, velocity, roll_rate, yaw_rate]
  output_units: [rad/s, m/s, rad/s, rad/s]
gust:
  # eq. (51) of the paper, flown at the trim airspeed; off here (the comparison turns it on)
  design_gust_velocity: 10.12
  gust_length: 15.24
  entry_velocity: 25.0
  direction: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # unused by the 6-DOF plant
  velocity_index: 0
  onset_time: 12.0
  distance_rate: airspeed
  enabled: false
reference_model:
  # the paper's eq. (52), its outputs read through this model's C
  A_m:
    - [0.6, -1.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [2.0, -2.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, -4.0, -600.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.1, -10.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, -4.0, -600.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.1, -10.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.6, -1.1]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0, -2.2]
  B_m:
    - [0.0, 0.5, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0]
    - [10.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 10.0, 0.0]
    - [0.0, 0.0, 0.0, 0.5]
    - [0.0, 0.0, 0.0, 0.0]
  initial_state: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
reference_command:
  # the paper's eq. (53) scaled to a small UAV: pitch-rate and roll-rate pulses of
  # 0.05 rad/s, +1 (about +1.3 m/s of airspeed), a yaw-rate sine of 0.05 rad/s at 1 rad/s
  channels:
    - [{start: 2.0, end: 4.0, offset: 0.05}]
    - [{start: 0.0, end: .inf, offset: 1.0}]
    - [{start: 4.0, end: 6.0, offset: 0.05}]
    - [{start: 6.0, end: 10.0, amplitude: 0.05, frequency: 1.0}]
controller:
  # gains chosen for the Aerosonde (the paper's K = 300 I, beta = 80 I were designed for
  # its Osprey model, whose C B is 20-60 times smaller; on the Aerosonde they drive the
  # 50 rad/s actuators unstable): the most damped of a random search of the linearized
  # closed loop with the first-order actuators (tanh(e / eps) as e / eps, Lambda below),
  # slowest mode -0.85 1/s, also -0.85 1/s without the actuators
  K:
    - [0.24, 0.0, 0.0, 0.0]
    - [0.0, 0.18, 0.0, 0.0]
    - [0.0, 0.0, 1.53, 0.0]
    - [0.0, 0.0, 0.0, 0.29]
  beta:
    - [0.0032, 0.0, 0.0, 0.0]
    - [0.0, 0.0018, 0.0, 0.0]
    - [0.0, 0.0, 0.055, 0.0]
    - [0.0, 0.0, 0.0, 0.024]
  Lambda:
    # 20 on pitch rate: the integral of its error is the pitch angle the controller gives
    # up to find the trim elevator (about delta_e* / (K Lambda)); 2 elsewhere, as the paper
    - [20.0, 0.0, 0.0, 0.0]
    - [0.0, 2.0, 0.0, 0.0]
    - [0.0, 0.0, 2.0, 0.0]
    - [0.0, 0.0, 0.0, 2.0]
  kind: robust_optimal
  sign: boundary_layer
  boundary_layer_width: 1.0e-3
weights:
  # Q = R^-1 (eq. 17)
  Q:
    - [0.1, 0.0, 0.0, 0.0]
    - [0.0, 0.02, 0.0, 0.0]
    - [0.0, 0.0, 0.05, 0.0]
    - [0.0, 0.0, 0.0, 0.2]
  R:
    - [10.0, 0.0, 0.0, 0.0]
    - [0.0, 50.0, 0.0, 0.0]
    - [0.0, 0.0, 20.0, 0.0]
    - [0.0, 0.0, 0.0, 5.0]
initial_state: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # at trim
final_time: 20.0
metrics:
  steady_state_window: 5.0
  J_input: u_bar
simulator:
  integration_scheme: runge_kutta3
  accuracy: 1.0e-5
  max_step_size: 0.05
