# The paper's simulation scenario (Tanyer, Tatlicioglu, Zergeroglu, section 5).
# Every number of the paper used by drake-osprey is here and nowhere else in the code.
# Units: velocity m/s, angles rad, rates rad/s, time s (as in the Osprey model of [18]).
model:
  # eq. (48)-(49): A = blkdiag(A_lon, A_lat), x = [v, alpha, q, theta, gamma, p, mu, phi]
  A:
    - [-0.15, 11.08, 0.08, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [-0.03, -7.17, 0.83, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, -37.35, -9.96, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, -0.69, -0.03, -0.99, 0.0]
    - [0.0, 0.0, 0.0, 0.0, -3.13, -12.92, 1.1, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 17.03, -0.10, -0.97, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -0.03, 0.0]
  # u = [elevator, thrust, aileron, rudder]
  B:
    - [3.0e-3, 0.06, 0.0, 0.0]
    - [1.0e-5, 1.0e-4, 0.0, 0.0]
    - [0.98, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 1.5, -0.02]
    - [0.0, 0.0, -0.09, 0.17]
    - [0.0, 0.0, 0.0, 0.0]
  # y = [q, v, p, mu]: C_lon picks pitch rate then velocity, C_lat roll rate then yaw rate.
  C:
    - [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]
  # eq. (50): f_lon[0] = -9.81 sin(theta), f_lat[0] = 0.39 sin(phi)
  disturbance_terms:
    - {row: 0, state_index: 3, coefficient: -9.81}
    - {row: 4, state_index: 7, coefficient: 0.39}
  state_names: [velocity, angle_of_attack, pitch_rate, pitch_angle,
                side_slip_angle, roll_rate, yaw_rate, bank_angle]
  input_names: [elevator, thrust, aileron, rudder]
  output_names: [pitch_rate, velocity, roll_rate, yaw_rate]
  output_units: [rad/s, m/s, rad/s, rad/s]
gust:
  # eq. (51): U_ds = 10.12 m/s, H = 15.24 m, V0 = 25 m/s
  design_gust_velocity: 10.12
  gust_length: 15.24
  entry_velocity: 25.0
  direction: [-11.1, 7.2, 37.4, 0.0, 0.0, 0.0, 0.0, 0.0]
  velocity_index: 0
  onset_time: 0.0              # assumption: the paper does not give t1
  distance_rate: velocity_state  # assumption: d_g = integral of v dt, as eq. (51) is written
  enabled: true
reference_model:
  # eq. (52), x_m(0) = 0 (assumption: the paper does not give it)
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
  # eq. (53), with u_s(0) = 1: steps switch on at their start time.
  channels:
    - [{start: 2.0, end: 4.0, offset: 0.2}]
    - [{start: 0.0, end: .inf, offset: 3.0}]
    - [{start: 4.0, end: 6.0, offset: 0.2}]
    - [{start: 6.0, end: 10.0, amplitude: 0.2, frequency: 1.0}]
controller:
  # eq. (54) and Lambda = 2 I
  K:
    - [300.0, 0.0, 0.0, 0.0]
    - [0.0, 300.03, 0.0, 0.0]
    - [0.0, 0.0, 300.0, 0.0]
    - [0.0, 0.0, 0.0, 300.1]
  beta:
    - [72.4, 0.0, 0.0, 0.0]
    - [0.0, 81.0, 0.0, 0.0]
    - [0.0, 0.0, 79.6, 0.0]
    - [0.0, 0.0, 0.0, 80.8]
  Lambda:
    - [2.0, 0.0, 0.0, 0.0]
    - [0.0, 2.0, 0.0, 0.0]
    - [0.0, 0.0, 2.0, 0.0]
    - [0.0, 0.0, 0.0, 2.0]
  kind: robust_optimal
  sign: boundary_layer
  boundary_layer_width: 1.0e-3
weights:
  # Q = R = I (section 5)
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
# x(0) of section 5
initial_state: [1.0, 0.0, 0.2, 0.0, 0.0, 0.2, 0.2, 0.0]
final_time: 20.0                # assumption: the horizon of the paper's figures
metrics:
  steady_state_window: null     # assumption: the last quarter of the run, at most 5 s (last 5 s of 20 s)
  J_input: u_bar                # eq. (12) as written
simulator:
  # error-controlled RK3 (chosen by measurement, see README, Speed)
  integration_scheme: runge_kutta3
  accuracy: 1.0e-5
  max_step_size: 0.05
  use_error_control: true
  publish_every_time_step: false
divergence_bound: 1.0e6
seed: 0
