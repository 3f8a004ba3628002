# A ROS 2 interface package: copy this folder into a colcon workspace's src/ and build it; then
# `ros2 topic echo /cotrans/prediction cotrans/msg/Prediction` shows a running team
# (docs/transport.md). Not part of the cotrans build.
cmake_minimum_required(VERSION 3.8)
project(cotrans)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME} "msg/Prediction.msg" "msg/MeasuredState.msg" "msg/AgentStatus.msg"
  "msg/Hello.msg" "msg/Goal.msg")
ament_package()
