"""Where the linear and nonlinear sides meet: comparisons, reports and the CLI."""
