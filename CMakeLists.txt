# One ROS 2 package, drillstring_sim: the interfaces from msg/ and srv/
# (rosidl: Python, C and C++ peers) and the Rust binaries (cargo), installed
# so that `ros2 run drillstring_sim drillstring_node` works after colcon.
cmake_minimum_required(VERSION 3.8)
project(drillstring_sim)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/BitState.msg"
  "msg/DownholeSample.msg"
  "msg/DrawworksCommand.msg"
  "msg/DrillingKpis.msg"
  "msg/HookLoad.msg"
  "msg/Incident.msg"
  "msg/SpanLateral.msg"
  "msg/SensorReading.msg"
  "msg/SpanLateralDisplacement.msg"
  "msg/SpeedSetpoint.msg"
  "msg/StabilizerReaction.msg"
  "msg/StabilizerReactions.msg"
  "msg/WallContact.msg"
  "msg/WallContacts.msg"
  "msg/SurfaceState.msg"
  "msg/SurfaceTorque.msg"
  "msg/VardCommand.msg"
  "srv/InjectIncident.srv"
  "srv/StepSimulation.srv"
  DEPENDENCIES std_msgs builtin_interfaces
)

# Where Cargo.toml, params/ and launch_scripts/ are: this directory, unless
# the package files were staged elsewhere (scripts/setup.sh does, so that a
# venv inside the repository is not inside CMake's source directory).
if(NOT DEFINED DRILLSTRING_ROOT)
  set(DRILLSTRING_ROOT "${CMAKE_CURRENT_SOURCE_DIR}")
endif()

option(BUILD_RUST_NODE "Build and install the Rust binaries with cargo" ON)
if(BUILD_RUST_NODE)
  find_program(CARGO cargo REQUIRED)
  if(NOT DEFINED CARGO_TARGET_DIR)
    set(CARGO_TARGET_DIR "${DRILLSTRING_ROOT}/target")
  endif()
  add_custom_target(drillstring_rust ALL
    COMMAND ${CARGO} build --release --locked
      --manifest-path "${DRILLSTRING_ROOT}/Cargo.toml"
      --target-dir "${CARGO_TARGET_DIR}"
      --bins
    WORKING_DIRECTORY "${DRILLSTRING_ROOT}"
    COMMENT "cargo build --release (drillstring_node, drillstring_sim)"
    USES_TERMINAL)
  install(PROGRAMS
    "${CARGO_TARGET_DIR}/release/drillstring_node"
    "${CARGO_TARGET_DIR}/release/drillstring_sim"
    DESTINATION lib/${PROJECT_NAME})
endif()

install(DIRECTORY "${DRILLSTRING_ROOT}/params" "${DRILLSTRING_ROOT}/launch_scripts"
  DESTINATION share/${PROJECT_NAME})

ament_export_dependencies(rosidl_default_runtime)
ament_package()
