"""Worked examples: the blocks composed in other Drake diagrams.

Run each with ``python -m drake_osprey.examples.<name>``:

- ``sensor_noise_saturation``: the paper's closed loop wired by hand, with Drake's
  ``RandomSource`` as Gaussian sensor noise on y and a ``Saturation`` on u; prints the
  tracking-error bound that remains.
- ``longitudinal``: the controller on a different plant, the longitudinal subsystem alone
  (n = 4, m = 2, its own Lemma 1 factorisation of C B), tracking its reference.
- ``fly_aerosonde``: the nonlinear 6-DOF Aerosonde block in a hand-built Diagram (trim,
  Lemma 1's D from Drake's Linearize, the robust optimal controller, deflection limits,
  Dryden turbulence), flying an airspeed command.
"""
