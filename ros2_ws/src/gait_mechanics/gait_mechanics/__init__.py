"""
Geometric-mechanics core of the gait suite: pure Python, no ROS.

Lie groups (:mod:`~gait_mechanics.lie`), system descriptions, the reduction
(:mod:`~gait_mechanics.reduction`), compiled and disk-cached evaluators
(:mod:`~gait_mechanics.model`), the system catalog, gaits, their evaluation and simulation,
and the command line ``gaitplan`` (:mod:`~gait_mechanics.cli`). Importing this package or
:mod:`~gait_mechanics.catalog` costs nothing: sympy is imported only by the modules that
derive.
"""
