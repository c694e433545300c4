"""The robot (RobotConfig, PhysicsConfig, the MjSpec builder) and the arenas it walks on."""
