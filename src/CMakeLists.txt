# The libraries, one per layer, each from an explicit source list (a new file is
# added here on purpose, so that its layer is a decision, not a glob).
#
#   hitrack_core   real-time core: math, models (the planar arm; the native
#                  spatial-algebra backend's dynamics, built from a plain
#                  description), tasks, references, the hierarchy (5)-(15), the
#                  laws (20)/(22), the controller, baselines; small setup-time
#                  helpers (common/). Depends on Eigen only.
#   hitrack_urdf   URDF reading and serial-chain extraction (urdfdom), the KDL
#                  reference backend, the native backend's URDF constructors.
#                  The native model is split so that a real-time program can
#                  link its dynamics without urdfdom; the loader's checks and
#                  messages stay in one place for both backends.
#   hitrack_sim    plants (the model itself, MuJoCo) and the closed-loop simulator.
#   hitrack_io     scenario files (YAML), logs and summaries.
#   hitrack_study  robustness studies: trials of a scenario with its start,
#                  integration, disturbances and model errors replaced, run on
#                  worker threads and condensed into tables.
#   hitrack_tools  plumbing that the command-line tool and other front ends
#                  share: plot process runner, staged output folders, the
#                  run-to-folder sequence, the model check.
#
# hitrack::hitrack links all of them (the umbrella target of hitrack 0.1).

set(HITRACK_CORE_SOURCES
  common/assert.cpp
  common/join_names.cpp
  common/text_file.cpp
  math/euler_angles.cpp
  math/jacobi_eigen.cpp
  math/damped_gram_inverse.cpp
  math/orientation_error.cpp
  math/small_products.cpp
  math/truncated_gram_pinv.cpp
  math/truncated_pinv.cpp
  model/native_model.cpp
  model/planar_arm.cpp
  model/robot_model.cpp
  tasks/bound_task.cpp
  tasks/circle_tasks.cpp
  tasks/euler_task.cpp
  tasks/gate_rules.cpp
  tasks/gated_task.cpp
  tasks/joint_task.cpp
  tasks/position_task.cpp
  tasks/task.cpp
  reference/frame_trajectory.cpp
  reference/hermite_joint_trajectory.cpp
  reference/ik_joint_trajectory.cpp
  reference/mapped_joint_trajectory.cpp
  reference/reference.cpp
  reference/streamed_reference.cpp
  reference/task_mapped_reference.cpp
  reference/waypoint_trajectory.cpp
  control/hierarchy.cpp
  control/hierarchy_kernel_dynamic.cpp
  control/hierarchy_kernel_fixed.cpp
  control/stack_decomposition.cpp
  control/stack_law.cpp
  control/torque_limiter.cpp
  control/tracking_controller.cpp
  control/tracking_law.cpp
  baselines/damped_hierarchy.cpp
  baselines/inverse_extended_jacobian.cpp
  baselines/nullspace_projection_law.cpp
  baselines/task_acceleration_targets.cpp
  baselines/task_jacobians.cpp
  baselines/weighted_tasks_law.cpp)
set(HITRACK_URDF_SOURCES
  model/kdl_model.cpp
  model/native_model_urdf.cpp
  model/urdf_support.cpp)
set(HITRACK_SIM_SOURCES
  sim/model_plant.cpp
  sim/mujoco_model.cpp
  sim/mujoco_plant.cpp
  sim/simulator.cpp)
set(HITRACK_IO_SOURCES
  io/demo_manifest.cpp
  io/replay_recorder.cpp
  io/run_recorder.cpp
  io/scenario.cpp
  io/scenario_run.cpp
  io/task_registry.cpp
  io/yaml_value.cpp)
set(HITRACK_STUDY_SOURCES
  study/controller_comparison.cpp
  study/error_channels.cpp
  study/robustness_study.cpp
  study/scenario_overrides.cpp
  study/start_sampler.cpp
  study/trial.cpp
  study/trial_pool.cpp)
set(HITRACK_TOOLS_SOURCES
  tools/model_check.cpp
  tools/plot_runner.cpp
  tools/replay_page.cpp
  tools/run_output.cpp
  tools/staged_directory.cpp)
foreach(layer CORE URDF SIM IO STUDY TOOLS)
  # absolute paths, so that a test can compile a layer's list a second time
  list(TRANSFORM HITRACK_${layer}_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
endforeach()

# hitrack_add_library(<name> <export name> <sources...>)
function(hitrack_add_library name export_name)
  add_library(${name} SHARED ${ARGN})
  add_library(hitrack::${export_name} ALIAS ${name})
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  hitrack_target_warnings(${name})
  set_target_properties(${name} PROPERTIES
    EXPORT_NAME ${export_name} VERSION ${PROJECT_VERSION} SOVERSION 0)
endfunction()

hitrack_add_library(hitrack_core core ${HITRACK_CORE_SOURCES})
target_link_libraries(hitrack_core PUBLIC Eigen3::Eigen)
# Built with -march=native, hitrack's classes have Eigen's AVX alignment: a
# program that links them needs the same flag, so it is part of the interface
if(HITRACK_NATIVE_ARCH)
  target_compile_options(hitrack_core INTERFACE -march=native)
endif()

hitrack_add_library(hitrack_urdf urdf ${HITRACK_URDF_SOURCES})
target_link_libraries(hitrack_urdf PUBLIC hitrack_core
  PRIVATE ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES})
target_include_directories(hitrack_urdf SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})

hitrack_add_library(hitrack_sim sim ${HITRACK_SIM_SOURCES})
# hitrack_urdf: urdfdom validates a URDF before MuJoCo's parser sees it
target_link_libraries(hitrack_sim PUBLIC hitrack_core PRIVATE hitrack_urdf mujoco::mujoco)
target_include_directories(hitrack_sim SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})

hitrack_add_library(hitrack_io io ${HITRACK_IO_SOURCES})
target_link_libraries(hitrack_io PUBLIC hitrack_core hitrack_urdf hitrack_sim PRIVATE yaml-cpp nlohmann_json::nlohmann_json)

hitrack_add_library(hitrack_study study ${HITRACK_STUDY_SOURCES})
target_link_libraries(hitrack_study PUBLIC hitrack_io nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp Threads::Threads)

hitrack_add_library(hitrack_tools tools ${HITRACK_TOOLS_SOURCES})
target_link_libraries(hitrack_tools PUBLIC hitrack_io
  PRIVATE nlohmann_json::nlohmann_json ${urdfdom_LIBRARIES})
target_include_directories(hitrack_tools SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})

add_library(hitrack INTERFACE)
add_library(hitrack::hitrack ALIAS hitrack)
target_link_libraries(hitrack INTERFACE
  hitrack_core hitrack_urdf hitrack_sim hitrack_io hitrack_study hitrack_tools)
