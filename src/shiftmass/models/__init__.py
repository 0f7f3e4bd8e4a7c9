"""Models: mass properties, environment, aerodynamics, actuators and controllers as small typed objects."""
