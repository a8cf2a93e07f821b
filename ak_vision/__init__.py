"""AKVision: the lab's distance measurement from a fixed overhead camera and a two-disc marker hat.

Pure core (no rclpy); the ROS node lives in ak_vision/node.py. Entry points:
MarkerPoseEstimator(camera_intrinsics, camera_pose, marker_geometry).estimate(rgb) -> Estimate | NotVisible,
and TravelTracker for distance / heading change since a reference pose.
"""
from .camera_model import CameraIntrinsics, CameraPose, PinholeCamera, lab_camera_intrinsics
from .markers import MarkerGeometry
from .pose_estimator import Estimate, MarkerPoseEstimator, NotVisible
from .travel_tracker import Travel, TravelTracker

__all__ = ["CameraIntrinsics", "CameraPose", "PinholeCamera", "lab_camera_intrinsics", "MarkerGeometry",
           "Estimate", "MarkerPoseEstimator", "NotVisible", "Travel", "TravelTracker"]
