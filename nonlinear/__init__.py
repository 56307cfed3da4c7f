"""Nonlinear 6-DOF simulation of the aircraft in JSBSim: trim, linearization, runs.

The only package that imports JSBSim.
"""
