"""The closed forms of the actuator's elements for a parameter set, with the set's defaults."""
