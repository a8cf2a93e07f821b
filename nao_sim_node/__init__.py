"""NAO simulation: the PyBullet world core (world.py) and its ROS node (node.py).

Importing the package stays cheap: joints/urdf_model need only numpy; world.py pulls pybullet.
"""
