"""Calibration on real flights: read flight logs, fit the vehicle's equations to them, replay a flight.

- :mod:`.logs`: the flight-log reader (NanoBench's CSV; a column map for others).
- :mod:`.model`: the fitted model, the FMUs' equations on casadi symbols.
- :mod:`.fit`: least squares over all flights at once, bounds and uncertainties.
- :mod:`.parameters`: a fit as SSP parameter sets for the Multirotor, Motors and IMU FMUs.
- :mod:`.replay`: the accelerometer and open-loop positions of a flight on the fitted plant.
- :mod:`.report`: residual tables and figures.
"""
