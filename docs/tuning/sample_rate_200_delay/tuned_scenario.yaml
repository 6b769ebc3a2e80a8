controller:
  K:
  - [101.55236633150943, 0.0, 0.0, 0.0]
  - [0.0, 101.55236633150943, 0.0, 0.0]
  - [0.0, 0.0, 101.55236633150943, 0.0]
  - [0.0, 0.0, 0.0, 101.55236633150943]
  Lambda:
  - [9.112006451661673, 0.0, 0.0, 0.0]
  - [0.0, 9.112006451661673, 0.0, 0.0]
  - [0.0, 0.0, 9.112006451661673, 0.0]
  - [0.0, 0.0, 0.0, 9.112006451661673]
  beta:
  - [71.5619326041973, 0.0, 0.0, 0.0]
  - [0.0, 71.5619326041973, 0.0, 0.0]
  - [0.0, 0.0, 71.5619326041973, 0.0]
  - [0.0, 0.0, 0.0, 71.5619326041973]
  boundary_layer_width: 0.003324625435106109
  kind: robust_optimal
  sample_rate: 200.0
  self_tuning: null
  sign: boundary_layer
divergence_bound: 1000000.0
final_time: 20.0
gust:
  design_gust_velocity: 10.12
  direction: [-11.1, 7.2, 37.4, 0.0, 0.0, 0.0, 0.0, 0.0]
  distance_rate: velocity_state
  enabled: true
  entry_velocity: 25.0
  gust_length: 15.24
  onset_time: 0.0
  velocity_index: 0
imperfections:
  actuator_time_constant: 0.0
  delay_model: transport
  gust_factor: 1.0
  input_delay: 0.005
  measurement_delay: 0.0
  noise_rate: 1000.0
  noise_seed: 0
  noise_std: []
  parameter_seed: 0
  parameter_uncertainty: 0.0
  rate_limit: []
  rate_limit_time_constant: 0.001
  saturation: []
initial_state: [1.0, 0.0, 0.2, 0.0, 0.0, 0.2, 0.2, 0.0]
lqr: {input_weight: 1.0, integral_weight: 1000000.0, state_weight: 1.0}
metrics: {J_input: u_bar, steady_state_window: 5.0}
minimum_step_size: 0.0
model:
  A:
  - [-0.15, 11.08, 0.08, 0.0, 0.0, 0.0, 0.0, 0.0]
  - [-0.03, -7.17, 0.83, 0.0, 0.0, 0.0, 0.0, 0.0]
  - [0.0, -37.35, -9.96, 0.0, 0.0, 0.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  - [0.0, 0.0, 0.0, 0.0, -0.69, -0.03, -0.99, 0.0]
  - [0.0, 0.0, 0.0, 0.0, -3.13, -12.92, 1.1, 0.0]
  - [0.0, 0.0, 0.0, 0.0, 17.03, -0.1, -0.97, 0.0]
  - [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -0.03, 0.0]
  B:
  - [0.003, 0.06, 0.0, 0.0]
  - [1.0e-05, 0.0001, 0.0, 0.0]
  - [0.98, 0.0, 0.0, 0.0]
  - [0.0, 0.0, 0.0, 0.0]
  - [0.0, 0.0, 0.0, 0.0]
  - [0.0, 0.0, 1.5, -0.02]
  - [0.0, 0.0, -0.09, 0.17]
  - [0.0, 0.0, 0.0, 0.0]
  C:
  - [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  - [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  - [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]
  disturbance_terms:
  - {coefficient: -9.81, row: 0, state_index: 3}
  - {coefficient: 0.39, row: 4, state_index: 7}
  input_names: [elevator, thrust, aileron, rudder]
  output_names: [pitch_rate, velocity, roll_rate, yaw_rate]
  output_units: [rad/s, m/s, rad/s, rad/s]
  state_names: [velocity, angle_of_attack, pitch_rate, pitch_angle, side_slip_angle,
    roll_rate, yaw_rate, bank_angle]
reference_command:
  channels:
  - - {amplitude: 0.0, end: 4.0, frequency: 0.0, offset: 0.2, phase: 0.0, start: 2.0}
  - - {amplitude: 0.0, end: .inf, frequency: 0.0, offset: 3.0, phase: 0.0, start: 0.0}
  - - {amplitude: 0.0, end: 6.0, frequency: 0.0, offset: 0.2, phase: 0.0, start: 4.0}
  - - {amplitude: 0.2, end: 10.0, frequency: 1.0, offset: 0.0, phase: 0.0, start: 6.0}
reference_model:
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
seed: 0
simulator: {accuracy: 1.0e-05, integration_scheme: runge_kutta3, max_step_size: 0.05,
  publish_every_time_step: false, start_time: 0.0, target_realtime_rate: 0.0, use_error_control: true}
wall_clock_limit: 600.0
weights:
  Q:
  - [1.0, 0.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
  R:
  - [1.0, 0.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
