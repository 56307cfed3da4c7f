"""Writes a JSBSim aircraft definition from an aircraft data file (no JSBSim import)."""
