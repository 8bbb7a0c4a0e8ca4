"""Physical models: the wing and its aerodynamics (actuators follow)."""
