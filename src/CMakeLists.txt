# Engine-neutral core: knows scenes, geometry, the tilt protocol and outputs, never an engine.
add_library(tiltbox_core STATIC
  core/json_reader.cpp
  core/scene.cpp
  core/reinforcement.cpp
  core/material.cpp
  core/slope_geometry.cpp
  core/packing.cpp
  core/packing_cache.cpp
  core/direct_shear.cpp
  core/adhesion.cpp
  core/slip_surface.cpp
  core/tilt_protocol.cpp
  core/failure_detector.cpp
  core/tilt_checkpoint.cpp
  core/tilt_test.cpp
  core/outputs.cpp
  core/lammps_export.cpp
)
target_include_directories(tiltbox_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tiltbox_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_options(tiltbox_core PRIVATE ${TILTBOX_WARNINGS})
target_compile_definitions(tiltbox_core PUBLIC
  TILTBOX_MATERIALS_DIR="${PROJECT_SOURCE_DIR}/scenes/materials")
tiltbox_precompile(tiltbox_core)

# Micromechanics of a run (engine-neutral): stress, fabric, mobilized friction, pictures.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
add_library(tiltbox_analysis STATIC
  analysis/stress.cpp
  analysis/strain.cpp
  analysis/slope_cells.cpp
  analysis/micromechanics.cpp
  analysis/reinforcement_loads.cpp
  analysis/vtk_writer.cpp
  analysis/pictures.cpp
  analysis/analysis_recorder.cpp
)
target_include_directories(tiltbox_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tiltbox_analysis PUBLIC tiltbox_core PRIVATE PkgConfig::CAIRO)
target_compile_options(tiltbox_analysis PRIVATE ${TILTBOX_WARNINGS})
tiltbox_precompile(tiltbox_analysis)

# Engine adapters: each turns the engine-neutral model into one engine's objects.
add_library(tiltbox_engines STATIC
  engines/engine_factory.cpp
  engines/box2d/box2d_engine.cpp
  engines/box2d/rolling_joints.cpp
  engines/dem/dem_engine.cpp
)
target_include_directories(tiltbox_engines PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tiltbox_engines PUBLIC tiltbox_core box2d::box2d OpenMP::OpenMP_CXX)
target_compile_options(tiltbox_engines PRIVATE ${TILTBOX_WARNINGS})
tiltbox_precompile(tiltbox_engines)

add_executable(tiltbox app/main.cpp app/progress.cpp app/run_lock.cpp app/shear_command.cpp app/sweep_command.cpp)
target_link_libraries(tiltbox PRIVATE tiltbox_engines tiltbox_analysis CLI11::CLI11)
target_compile_options(tiltbox PRIVATE ${TILTBOX_WARNINGS})
tiltbox_precompile(tiltbox)
