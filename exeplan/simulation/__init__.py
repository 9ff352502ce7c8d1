"""Simulation: a MuJoCo workcell in which plans are executed and validated."""
