cmake_minimum_required(VERSION 3.8)
project(gait_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(nav_msgs REQUIRED)
find_package(trajectory_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/GaitInfo.msg"
  "msg/GaitPrediction.msg"
  "msg/ExecutorState.msg"
  "msg/GaitRequest.msg"
  "msg/JointTolerance.msg"
  "srv/PlanGait.srv"
  "srv/ListGaits.srv"
  "action/ExecuteGait.action"
  "action/FollowTrajectory.action"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs nav_msgs trajectory_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
