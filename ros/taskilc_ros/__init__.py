"""ROS 2 nodes for taskilc: the controller and its learning between trials on a ros2_control
robot's interfaces (`taskilc_ros.controller`), a simulated robot speaking the same interfaces
(`taskilc_ros.sim`), the operator's trial loop (`taskilc_ros.client`), and the same trials in one
process without ROS (`taskilc_ros.inprocess`). `taskilc_ros.session` and `taskilc_ros.plant`
import neither rclpy nor the message packages' ROS parts."""

__version__ = "0.1.0"
