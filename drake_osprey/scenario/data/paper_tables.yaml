# The published values of Tables 1-4 (Tanyer, Tatlicioglu, Zergeroglu, section 5).
# Every table value of the paper used by drake-osprey is here and nowhere else in the code.
# Outputs are named as in paper_scenario.yaml (model.output_names); Q and R are the scalar
# multiples of the 4x4 identity (Q = q I_4, R = r I_4).
source: >-
  I. Tanyer, E. Tatlicioglu, E. Zergeroglu, "Output tracking control of an aircraft subject
  to additive state dependent disturbance: an optimal control approach", section 5
table_1:
  caption: "Table 1: Tabulated steady state error values for 5 simulation runs"
  quantity: average maximum steady state error
  runs: 5
  rows:
    - {output: velocity, label: Forward velocity, value: 3.2e-4}
    - {output: pitch_rate, label: Pitch rate, value: 1.0e-4}
    - {output: roll_rate, label: Roll rate, value: 3.7e-3}
    - {output: yaw_rate, label: Yaw rate, value: 1.5e-3}
table_2:
  caption: "Table 2: Tabulated root mean square error values for 5 simulation runs"
  quantity: average root mean square error
  runs: 5
  rows:
    - {output: velocity, label: Forward velocity, value: 0.800}
    - {output: pitch_rate, label: Pitch rate, value: 0.089}
    - {output: roll_rate, label: Roll rate, value: 0.089}
    - {output: yaw_rate, label: Yaw rate, value: 0.086}
table_3:
  caption: "Table 3: Tabulated performance index J for different values of weighting matrix R"
  quantity: performance index J
  rows:
    - {Q: 0.01, R: 100.0, value: 2.5074e9}
    - {Q: 0.1, R: 10.0, value: 2.5077e8}
    - {Q: 1.0, R: 1.0, value: 2.5411e7}
    - {Q: 10.0, R: 0.1, value: 5.8484e6}
    - {Q: 100.0, R: 0.01, value: 3.3594e7}
table_4:
  caption: "Table 4: Comparison of robust controller and robust optimal controller"
  quantity: mean squared error
  robust: 7.1e-3          # the robust controller of [32] (no Q, R)
  optimal:
    - {Q: 10.0, R: 0.1, value: 7.0e-3}
    - {Q: 100.0, R: 0.01, value: 6.5e-3}
    - {Q: 1000.0, R: 0.001, value: 4.6e-3}
