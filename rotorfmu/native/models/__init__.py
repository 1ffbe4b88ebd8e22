"""One module per native FMU: the casadi Functions its model file calls.

Each module defines ``IDENTIFIER`` (the twin's model identifier), ``MODEL_FILE`` (its
hand-written C model file in ``rotorfmu/native/c/``), ``STATE_VARIABLES`` (base names of
the Model Exchange states, empty for Co-Simulation only) and ``functions(values)``,
which returns the casadi Functions built from :mod:`rotorfmu.models` on the symbols of
``values`` (:class:`rotorfmu.native.symbolic.Values`).
"""
