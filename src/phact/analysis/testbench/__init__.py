"""Virtual tests on the non-linear model, the measurements read off their runs, and fits."""
