# tests for simulation
