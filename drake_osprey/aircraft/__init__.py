"""The nonlinear 6-DOF fixed-wing aircraft: parameters, equations of motion, trim,
linearization and Dryden turbulence (the Aerosonde of Beard and McLain 2012 shipped).

The Drake block is :class:`drake_osprey.systems.aircraft6dof.FixedWingAircraft`; the closed
loop around it is :mod:`drake_osprey.loop.sixdof`.
"""
