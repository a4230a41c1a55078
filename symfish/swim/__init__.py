"""Free swimming: compiled simulation, heading control, metrics, point-to-point and ORE studies."""
