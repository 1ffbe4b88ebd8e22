"""``rotorpy.utils``: post-processing, plotting, animation and map utilities for RotorPy scripts.

:mod:`.postprocessing` (``unpack_sim_data``), :mod:`.plotter` (``Plotter``),
:mod:`.animate` (``animate``), :mod:`.occupancy_map` (``OccupancyMap``) and
:mod:`.shapes` (``Cuboid``, ``Quadrotor``: drawing in 3-D).
"""
