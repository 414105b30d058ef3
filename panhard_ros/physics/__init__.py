"""The physics: vehicle parameters, kinetostatics, the linear and nonlinear roll-plane models."""
