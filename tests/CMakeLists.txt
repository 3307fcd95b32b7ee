find_package(GTest REQUIRED)

add_executable(tiltbox_tests
  scene_validation_test.cpp
  box2d_engine_test.cpp
  dem_engine_test.cpp
  tilt_geometry_test.cpp
  failure_detection_test.cpp
  packing_test.cpp
  end_to_end_test.cpp
  lammps_export_test.cpp
  rigid_body_test.cpp
  rolling_resistance_test.cpp
  direct_shear_test.cpp
  adhesion_test.cpp
  slip_surface_test.cpp
  micromechanics_test.cpp
  strain_test.cpp
  fuzz_regression_test.cpp
  freeze_test.cpp
  stability_test.cpp
  checkpoint_test.cpp
  sweep_test.cpp
  reinforcement_test.cpp
  reinforcement_loads_test.cpp
)
target_link_libraries(tiltbox_tests PRIVATE tiltbox_engines tiltbox_analysis GTest::gtest_main)
target_compile_options(tiltbox_tests PRIVATE ${TILTBOX_WARNINGS})
tiltbox_precompile(tiltbox_tests <gtest/gtest.h>)
# The test files hold set-up and assertions; the physics they drive runs in the libraries,
# which keep the build type's optimization. -O1 here halves the files' compile time.
target_compile_options(tiltbox_tests PRIVATE $<$<CONFIG:Release>:-O1>)
target_compile_definitions(tiltbox_tests PRIVATE
  TILTBOX_BINARY="$<TARGET_FILE:tiltbox>"
  TILTBOX_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
  TILTBOX_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools"
  TILTBOX_FUZZ_REGRESSIONS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz-regressions")
add_dependencies(tiltbox_tests tiltbox)

include(GoogleTest)
gtest_discover_tests(tiltbox_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The benchmark report's choice of each engine's default (tools/bench_report.py) and the
# validation table's merge of this machine's runs with the archived ones
# (tools/validation_report.py), the page of what the nails carried
# (tools/reinforcement_report.py) and the nail-angle page (tools/nail_angle_report.py), on
# synthetic data: a tool whose conclusion lands in docs is tested like the code.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME BenchReport.ChoosesTheDefault
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/bench_report_test.py)
add_test(NAME ValidationReport.AddsToTheArchivedTable
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/validation_report_test.py)
add_test(NAME ReinforcementReport.TablesWhatTheNailsCarried
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/reinforcement_report_test.py)
add_test(NAME NailAngleReport.TablesTheStudyAgainstSigma3
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/nail_angle_report_test.py)
# tools/validate itself, run with this build's binary: --report-only tabulates the folder's
# own sweep and leaves its sweep.json as the run wrote it; --long-run tabulates a completed
# tools/long-run as the sweep would have.
add_test(NAME Validate.ReportOnlyKeepsTheFoldersSweep
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/validate_test.py)
set_tests_properties(Validate.ReportOnlyKeepsTheFoldersSweep PROPERTIES
                     ENVIRONMENT "TILTBOX_BIN=$<TARGET_FILE:tiltbox>")
# tools/convergence refuses bad input before it starts a study (exit 2, the file and JSON path).
add_test(NAME Convergence.RefusesBadInput
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/convergence_test.py)
set_tests_properties(Convergence.RefusesBadInput PROPERTIES
                     ENVIRONMENT "TILTBOX_BIN=$<TARGET_FILE:tiltbox>")
