# Bad scenarios and the exact one-line message each must produce (tests/test_validation.py).
# Each entry: `set` (a list of --set style overrides applied to the paper scenario) or
# `yaml` (a scenario file's text, loaded alone), and `message` (the whole error text).
- name: beta wrong shape
  set: ["controller.beta=[[72.4, 81], [0, 81]]"]
  message: "controller.beta: must be a positive diagonal 4x4 matrix, got [[72.4, 81.0], [0.0, 81.0]]"
- name: beta negative
  set: ["controller.beta[1][1]=-81"]
  message: "controller.beta: must be a positive diagonal 4x4 matrix, got [[72.4, 0.0, 0.0, 0.0], [0.0, -81.0, 0.0, 0.0], [0.0, ...]"
- name: K off-diagonal
  set: ["controller.K[0][1]=1"]
  message: "controller.K: must be a positive diagonal 4x4 matrix, got [[300.0, 1.0, 0.0, 0.0], [0.0, 300.03, 0.0, 0.0], ...]"
- name: Lambda zero
  set: ["controller.Lambda[2][2]=0"]
  message: "controller.Lambda: must be a positive diagonal 4x4 matrix, got [[2.0, 0.0, 0.0, 0.0], [0.0, 2.0, 0.0, 0.0], [0.0, ...]"
- name: Lambda a scalar
  set: ["controller.Lambda=2"]
  message: "controller.Lambda: must be a list, got 2"
- name: beta entry a string
  set: ["controller.beta[0][0]=big"]
  message: "controller.beta[0][0]: must be a number, got 'big'"
- name: K entry a bool
  set: ["controller.K[3][3]=true"]
  message: "controller.K[3][3]: must be a number, got True"
- name: K entry NaN
  set: ["controller.K[0][0]=.nan"]
  message: "controller.K[0][0]: must be finite, got nan"
- name: unknown sign mode
  set: ["controller.sign=smooth"]
  message: "controller.sign: must be one of boundary_layer, exact, got 'smooth'"
- name: unknown controller kind
  set: ["controller.kind=pid"]
  message: "controller.kind: must be one of robust_optimal, robust, analytic, got 'pid'"
- name: boundary layer negative
  set: ["controller.boundary_layer_width=-0.001"]
  message: "controller.boundary_layer_width: must be positive and finite, got -0.001"
- name: unknown controller key
  set: ["controller.gain=3"]
  message: "controller.gain: unknown key (known keys: K, beta, Lambda, kind, sign, boundary_layer_width, self_tuning)"
- name: R not positive definite
  set: ["weights.R[0][0]=-1"]
  message: "weights.R: must be a symmetric positive definite 4x4 matrix, got [[-1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, ...]"
- name: Q not symmetric
  set: ["weights.Q[0][1]=0.5"]
  message: "weights.Q: must be a symmetric positive definite 4x4 matrix, got [[1.0, 0.5, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, ...]"
- name: A ragged
  set: ["model.A[3]=[0, 0, 1]"]
  message: "model.A: must be a matrix with rows of equal length, got row lengths [8, 8, 8, 3, 8, 8, 8, 8]: [[-0.15, 11.08, 0.08, 0.0, 0.0, 0.0, 0.0, 0.0], ...]"
- name: B wrong rows
  set: ["model.B=[[1, 0, 0, 0]]"]
  message: "model.B: must have shape 8x4, got shape 1x4: [[1.0, 0.0, 0.0, 0.0]]"
- name: A infinite entry
  set: ["model.A[0][0]=.inf"]
  message: "model.A[0][0]: must be finite, got inf"
- name: CB first leading minor vanishes
  set: ["model.B[2][0]=0"]
  message: "model: C B leading principal minor 1 (of the top-left 1x1 block) vanishes (pivot 0); Lemma 1 needs all leading minors non-zero"
- name: disturbance term row out of range
  set: ["model.disturbance_terms[0].row=8"]
  message: "model.disturbance_terms[0].row: must be an integer in [0, 8), got 8"
- name: state names wrong count
  set: ["model.state_names=[a, b]"]
  message: "model.state_names: must have 8 entries, got 2"
- name: A_m not Hurwitz
  # top-left block [[5, -1.1], [2, -2.2]]: trace 2.8, det -8.8, so 1.4 + sqrt(1.96 + 8.8)
  set: ["reference_model.A_m[0][0]=5"]
  message: "reference_model.A_m: must be Hurwitz (all eigenvalues with negative real part), got an eigenvalue with real part 4.68024"
- name: x_m(0) wrong length
  set: ["reference_model.initial_state=[0, 0]"]
  message: "reference_model.initial_state: must have shape 8, got shape 2: [0.0, 0.0]"
- name: segment end before start
  set: ["reference_command.channels[0][0].end=1"]
  message: "reference_command.channels[0][0].end: must be a time greater than start = 2 (.inf allowed), got 1.0"
- name: segments out of order
  set: ["reference_command.channels[0]=[{start: 5, end: 6}, {start: 1, end: 2}]"]
  message: "reference_command.channels[0][1].start: segments must be in increasing start time, got 1 after 5"
- name: segment start negative
  set: ["reference_command.channels[3][0].start=-1"]
  message: "reference_command.channels[3][0].start: must be a non-negative finite time, got -1.0"
- name: wrong channel count
  set: ["reference_command.channels=[[], []]"]
  message: "reference_command.channels: must have 4 channels, got 2"
- name: gust velocity index negative
  set: ["gust.velocity_index=-1"]
  message: "gust.velocity_index: must be an integer in [0, 8), got -1"
- name: gust length zero
  set: ["gust.gust_length=0"]
  message: "gust.gust_length: must be positive and finite, got 0.0"
- name: gust direction too short
  set: ["gust.direction=[1, 2, 3]"]
  message: "gust.direction: must have shape 8, got shape 3: [1.0, 2.0, 3.0]"
- name: gust enabled not a bool
  set: ["gust.enabled=yes please"]
  message: "gust.enabled: must be true or false, got 'yes please'"
- name: gust distance rate unknown
  set: ["gust.distance_rate=groundspeed"]
  message: "gust.distance_rate: must be one of velocity_state, airspeed, got 'groundspeed'"
- name: initial state wrong length
  set: ["initial_state=[1, 0, 0.2]"]
  message: "initial_state: must have shape 8, got shape 3: [1.0, 0.0, 0.2]"
- name: initial state beyond divergence bound
  set: ["initial_state[0]=2e6"]
  message: "initial_state: must lie within divergence_bound = 1e+06, got an entry of magnitude 2e+06"
- name: final time zero
  set: ["final_time=0"]
  message: "final_time: must be positive and finite, got 0.0"
- name: final time NaN
  set: ["final_time=.nan"]
  message: "final_time: must be positive and finite, got nan"
- name: final time a string
  set: ["final_time=soon"]
  message: "final_time: must be a number, got 'soon'"
- name: steady-state window beyond the run
  set: ["final_time=3"]
  message: "metrics.steady_state_window: must be in (0, final_time = 3], got 5.0"
- name: unknown J input
  set: ["metrics.J_input=w"]
  message: "metrics.J_input: must be one of u_bar, u, got 'w'"
- name: unknown integration scheme
  set: ["simulator.integration_scheme=rk45"]
  message: "simulator.integration_scheme: must be one of bogacki_shampine3, explicit_euler, implicit_euler, radau1, radau3, runge_kutta2, runge_kutta3, runge_kutta5, semi_explicit_euler, velocity_implicit_euler, got 'rk45'"
- name: accuracy negative
  set: ["simulator.accuracy=-1e-5"]
  message: "simulator.accuracy: must be positive and finite, got -1e-05"
- name: max step a bool
  set: ["simulator.max_step_size=false"]
  message: "simulator.max_step_size: must be a number, got False"
- name: start time not zero
  set: ["simulator.start_time=1"]
  message: "simulator.start_time: must be 0 (eq. 24 integrates from 0), got 1.0"
- name: unknown simulator key
  set: ["simulator.accurracy=1e-5"]
  message: "simulator.accurracy: unknown key (known keys: accuracy, integration_scheme, max_step_size, publish_every_time_step, start_time, target_realtime_rate, use_error_control)"
- name: minimum step above maximum
  set: ["minimum_step_size=0.5"]
  message: "minimum_step_size: must not exceed simulator.max_step_size = 0.1, got 0.5"
- name: divergence bound negative
  set: ["divergence_bound=-1"]
  message: "divergence_bound: must be positive and finite, got -1.0"
- name: seed fractional
  set: ["seed=1.5"]
  message: "seed: must be an integer, got 1.5"
- name: list index out of range
  set: ["initial_state[8]=0"]
  message: "initial_state[8]: index out of range (the list has 8 entries)"
- name: override without value
  set: ["final_time"]
  message: "--set final_time: must look like dotted.path=VALUE"
- name: unknown top-level key in a file
  yaml: "modle: {}\n"
  message: "modle: unknown key (known keys: model, gust, reference_model, reference_command, controller, weights, initial_state, final_time, metrics, simulator, divergence_bound, seed, minimum_step_size)"
- name: missing required key in a file
  yaml: "gust: {}\n"
  message: "gust.design_gust_velocity: missing required key"
- name: model not a mapping in a file
  yaml: "model: [1, 2]\n"
  message: "model: must be a mapping, got [1, 2]"
- name: not YAML
  yaml: "model: [\n"
  message: "<yaml text>: not valid YAML: expected the node content, but found '<stream end>' (line 2, column 1)"
