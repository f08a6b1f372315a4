"""Linear analysis on the linear model (Chapter 4): linearization, stability, impedance, FRFs."""
