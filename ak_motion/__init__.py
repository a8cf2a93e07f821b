"""AKMotion: the walk-controller core (planner, preview control, leg IK, arms, safety) and its node.

The core modules are pure Python (numpy/scipy); only ak_motion.node imports rclpy.
"""
