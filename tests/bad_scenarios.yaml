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
  message: "controller.kind: must be one of robust_optimal, robust, analytic, lqr, got 'pid'"
- name: boundary layer negative
  set: ["controller.boundary_layer_width=-0.001"]
  message: "controller.boundary_layer_width: must be positive and finite, got -0.001"
- name: unknown controller key
  set: ["controller.gain=3"]
  message: "controller.gain: unknown key (known keys: K, beta, Lambda, kind, sign, boundary_layer_width, sample_rate, self_tuning)"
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
  set: ["final_time=3", "metrics.steady_state_window=5"]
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
  message: "minimum_step_size: must not exceed simulator.max_step_size = 0.05, got 0.5"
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
  message: "modle: unknown key (known keys: model, gust, reference_model, reference_command, controller, weights, initial_state, final_time, metrics, simulator, divergence_bound, seed, minimum_step_size, wall_clock_limit, max_logged_steps, imperfections, lqr, plant)"
- name: missing required key in a file
  yaml: "gust: {}\n"
  message: "gust.design_gust_velocity: missing required key"
- name: model not a mapping in a file
  yaml: "model: [1, 2]\n"
  message: "model: must be a mapping, got [1, 2]"
- name: not YAML
  yaml: "model: [\n"
  message: "<yaml text>: not valid YAML: expected the node content, but found '<stream end>' (line 2, column 1)"
# YAML hardening, names, limits (messages checked by hand when added).
- name: YAML alias
  yaml: 'a: &x [1, 2]

    model: *x

    '
  message: '<yaml text>: aliases (*x) are not allowed (line 2, column 8)'
- name: YAML alias bomb
  yaml: 'a: &a [x, x, x, x, x, x, x, x, x]

    b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]

    c: [*b, *b, *b, *b, *b, *b, *b, *b, *b]

    '
  message: '<yaml text>: aliases (*a) are not allowed (line 2, column 8)'
- name: YAML non-string key
  yaml: "model:\n  1: 2\n"
  message: '<yaml text>: model: mapping keys must be strings, got 1 (line 2, column 3)'
- name: YAML boolean key
  yaml: 'true: 1

    '
  message: '<yaml text>: <root>: mapping keys must be strings, got True (line 1, column 1)'
- name: YAML null key
  yaml: '~: 1

    '
  message: '<yaml text>: <root>: mapping keys must be strings, got None (line 1, column 1)'
- name: YAML collection key
  yaml: '? [a, b]

    : 1

    '
  message: '<yaml text>: <root>: mapping keys must be strings, got a collection (line 1, column 3)'
- name: YAML duplicate root key
  yaml: 'final_time: 1

    final_time: 2

    '
  message: '<yaml text>: final_time: duplicate key (line 2, column 1)'
- name: YAML duplicate nested key
  yaml: "gust:\n  gust_length: 1\n  gust_length: 2\n"
  message: '<yaml text>: gust.gust_length: duplicate key (line 3, column 3)'
- name: YAML underscore root key
  yaml: '_template: {a: 1}

    '
  message: '_template: unknown key (known keys: model, gust, reference_model, reference_command, controller, weights, initial_state, final_time, metrics, simulator, divergence_bound, seed, minimum_step_size, wall_clock_limit, max_logged_steps, imperfections, lqr, plant)'
- name: YAML python tag
  yaml: 'model: !!python/object:os.system {}

    '
  message: '<yaml text>: model: tag ''tag:yaml.org,2002:python/object:os.system'' is not allowed (line 1, column 8)'
- name: YAML custom tag
  yaml: 'model: !Gaussian {mean: 1}

    '
  message: '<yaml text>: model: tag ''!Gaussian'' is not allowed (line 1, column 8)'
- name: YAML int tag
  yaml: 'final_time: !!int 20

    '
  message: '<yaml text>: final_time: tag ''tag:yaml.org,2002:int'' is not allowed (line 1, column 13)'
- name: YAML merge key
  yaml: "gust:\n  <<: {gust_length: 2}\n"
  message: '<yaml text>: gust: merge keys (<<) are not allowed (line 2, column 3)'
- name: YAML deep nesting
  yaml: 'a: [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]

    '
  message: '<yaml text>: a[0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0]: nested deeper than 32 levels (line 1, column 36)'
- name: YAML integer of 400 digits
  yaml: 'seed: 9999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999

    '
  message: '<yaml text>: seed: integer out of range (|n| <= 2**63), got ''9999999999999999999999999999999999999999999999999999999 ... (line 1, column 7)'
- name: final_time sexagesimal 1:30
  set:
  - final_time=1:30
  message: 'final_time: must be a number, got ''1:30'''
- name: gust enabled off
  set:
  - gust.enabled=off
  message: 'gust.enabled: must be true or false, got ''off'''
- name: gust enabled yes
  set:
  - gust.enabled=yes
  message: 'gust.enabled: must be true or false, got ''yes'''
- name: final_time a quoted number
  set:
  - final_time="20"
  message: 'final_time: must be a number, got ''20'''
- name: K entry an integer beyond 2**63
  set:
  - controller.K[0][0]=999999999999999999999999999999
  message: 'controller.K[0][0]: integer out of range (|n| <= 2**63), got ''999999999999999999999999999999'''
- name: alias in --set
  set:
  - final_time=*x
  message: 'final_time: aliases (*x) are not allowed'
- name: output names duplicate
  set:
  - model.output_names=[a, a, b, c]
  message: 'model.output_names[1]: duplicate name ''a'' (also model.output_names[0])'
- name: output name with a comma
  set:
  - model.output_names=["a,b", x, y, z]
  message: 'model.output_names[0]: must be 1 to 64 letters, digits or _, got ''a,b'''
- name: output name with a newline
  set:
  - model.output_names=["a\nb", x, y, z]
  message: 'model.output_names[0]: must be 1 to 64 letters, digits or _, got ''a\nb'''
- name: output name empty
  set:
  - model.output_names=["", x, y, z]
  message: 'model.output_names[0]: must be 1 to 64 letters, digits or _, got '''''
- name: output name with a terminal control sequence
  set:
  - model.output_names=["\e[31mred", x, y, z]
  message: 'model.output_names[0]: must be 1 to 64 letters, digits or _, got ''\x1b[31mred'''
- name: state name with a space
  set:
  - model.state_names=[v, "angle of attack", q, th, g, p, mu, phi]
  message: 'model.state_names[1]: must be 1 to 64 letters, digits or _, got ''angle of attack'''
- name: input names duplicate
  set:
  - model.input_names=[e, t, e, r]
  message: 'model.input_names[2]: duplicate name ''e'' (also model.input_names[0])'
- name: output names making one CSV column twice
  set:
  - model.output_names=[a, a_ref, b, c]
  message: 'model.output_names[1]: makes the trajectory.csv column ''a_ref'' twice (also from model.output_names[0])'
- name: output unit with mathtext
  set:
  - model.output_units=["$\\frac", m/s, rad/s, rad/s]
  message: 'model.output_units[0]: must be at most 16 of letters, digits and _ / ^ * . -, got ''$\\frac'''
- name: more than 64 reference segments
  set:
  - 'reference_command.channels[0]=[{start: 0, end: 0.5}, {start: 1, end: 1.5}, {start: 2, end: 2.5}, {start: 3, end: 3.5}, {start: 4, end: 4.5}, {start: 5, end: 5.5}, {start: 6, end: 6.5}, {start: 7, end: 7.5}, {start: 8, end: 8.5}, {start: 9, end: 9.5}, {start: 10, end: 10.5}, {start: 11, end: 11.5}, {start: 12, end: 12.5}, {start: 13, end: 13.5}, {start: 14, end: 14.5}, {start: 15, end: 15.5}, {start: 16, end: 16.5}, {start: 17, end: 17.5}, {start: 18, end: 18.5}, {start: 19, end: 19.5}, {start: 20, end: 20.5}, {start: 21, end: 21.5}, {start: 22, end: 22.5}, {start: 23, end: 23.5}, {start: 24, end: 24.5}, {start: 25, end: 25.5}, {start: 26, end: 26.5}, {start: 27, end: 27.5}, {start: 28, end: 28.5}, {start: 29, end: 29.5}, {start: 30, end: 30.5}, {start: 31, end: 31.5}, {start: 32, end: 32.5}, {start: 33, end: 33.5}, {start: 34, end: 34.5}, {start: 35, end: 35.5}, {start: 36, end: 36.5}, {start: 37, end: 37.5}, {start: 38, end: 38.5}, {start: 39, end: 39.5}, {start: 40, end: 40.5}, {start: 41, end: 41.5}, {start: 42, end: 42.5}, {start: 43, end: 43.5}, {start: 44, end: 44.5}, {start: 45, end: 45.5}, {start: 46, end: 46.5}, {start: 47, end: 47.5}, {start: 48, end: 48.5}, {start: 49, end: 49.5}, {start: 50, end: 50.5}, {start: 51, end: 51.5}, {start: 52, end: 52.5}, {start: 53, end: 53.5}, {start: 54, end: 54.5}, {start: 55, end: 55.5}, {start: 56, end: 56.5}, {start: 57, end: 57.5}, {start: 58, end: 58.5}, {start: 59, end: 59.5}, {start: 60, end: 60.5}, {start: 61, end: 61.5}, {start: 62, end: 62.5}, {start: 63, end: 63.5}, {start: 64, end: 64.5}, {start: 65, end: 65.5}, {start: 66, end: 66.5}, {start: 67, end: 67.5}, {start: 68, end: 68.5}, {start: 69, end: 69.5}]'
  message: 'reference_command.channels: at most 64 segments in all, got 73'
- name: R so small its inverse overflows
  set:
  - weights.R=[[1e-320,0,0,0],[0,1e-320,0,0],[0,0,1e-320,0],[0,0,0,1e-320]]
  message: 'weights.R: must be well conditioned (condition number < 1e12, finite inverse), got condition number 1'
- name: R ill conditioned
  set:
  - weights.R=[[1e-13,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]
  message: 'weights.R: must be well conditioned (condition number < 1e12, finite inverse), got condition number 1e+13'
- name: max step below the default minimum step
  set:
  - simulator.max_step_size=1e-300
  message: 'simulator.max_step_size: must be at least the minimum step max(1e-06 x simulator.accuracy, 1e-14 x final_time) = 1e-11 s, got 1e-300'
- name: wall clock limit zero
  set:
  - wall_clock_limit=0
  message: 'wall_clock_limit: must be positive and finite, got 0.0'
- name: wall clock limit a string
  set:
  - wall_clock_limit=10min
  message: 'wall_clock_limit: must be a number, got ''10min'''
- name: A_m entries near the float limit
  set:
  - reference_model.A_m[0][0]=1e308
  - reference_model.A_m[0][1]=1e308
  message: 'reference_model.A_m: must be Hurwitz (all eigenvalues with negative real part), got an eigenvalue with real part 1e+308'
- name: initial K outside the self-tuning bounds
  set:
  - controller.self_tuning.K_bounds=[1, 2]
  message: 'controller.K[0][0]: must lie in controller.self_tuning.K_bounds [1, 2], got 300'
- name: accuracy so coarse the minimum step exceeds the largest step
  set:
  - simulator.accuracy=1e300
  message: 'simulator.max_step_size: must be at least the minimum step max(1e-06 x simulator.accuracy, 1e-14 x final_time) = 1e+294 s, got 0.05'
