"""One module per native FMU: the casadi Functions its model file calls.

Each module defines ``IDENTIFIER`` (the twin's model identifier), ``MODEL_FILE`` (its
hand-written C model file in ``rotorfmu/native/c/``), ``STATE_VARIABLES`` (base names of
the Model Exchange states, empty for Co-Simulation only) and ``functions(values)``,
which returns the casadi Functions built from :mod:`rotorfmu.models` on the symbols of
``values`` (:class:`rotorfmu.native.symbolic.Values`).

Optional: ``GROUND_EVENT`` (the ground contact as a Model Exchange event, see
:func:`rotorfmu.native.description.event_variables`), and for an FMU with no single
pythonfmu twin (``rotorfmu.native.build.COMBINED``) ``twin()``, the class whose table,
description and experiment it has, and ``TWINS``, the twins its table is made of.
"""
