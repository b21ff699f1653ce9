find_package(Catch2 2 REQUIRED)
include(Catch)
# under the sanitizers, LeakSanitizer ignores the leaks inside OSMesa and fontconfig (lsan.supp)
set(HEXO_TEST_ENV "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")  # quiet: tests read stderr

add_executable(hexo_tests
  test_rnea.cpp
  test_model.cpp
  test_dh.cpp
  test_inverse_dynamics.cpp
  test_signal.cpp
  test_dae.cpp
  test_verify.cpp
  test_replay.cpp
  test_opensim.cpp
  test_inputs.cpp
  test_opensim_io.cpp
  test_motion_fit.cpp
  test_exo_modes.cpp
  test_exo_design.cpp
  test_subject_model.cpp
  test_kinematics_storage.cpp
  test_side_worker.cpp
  test_kept_allocator.cpp
  alloc_counter.cpp
)
target_link_libraries(hexo_tests PRIVATE hexo Catch2::Catch2WithMain)
# test_dae.cpp checks the library's compiled SUNDIALS vector operations (src/ida_ops.hpp) against
# SUNDIALS' own serial module, so it sees that private header and links SUNDIALS itself
target_include_directories(hexo_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hexo_tests PRIVATE SUNDIALS::ida SUNDIALS::sunmatrixsparse)
target_compile_options(hexo_tests PRIVATE ${HEXO_WARNINGS})
target_compile_definitions(hexo_tests PRIVATE
  HEXO_TEST_MODEL="${PROJECT_SOURCE_DIR}/models/human_exo.urdf"
  HEXO_TEST_SUBJECT_MODEL="${PROJECT_SOURCE_DIR}/models/subject01_exo.urdf"
  HEXO_TEST_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
# --warn NoTests: a test whose name ctest cannot pass back to Catch (a ";" in it) runs nothing and must fail
catch_discover_tests(hexo_tests TEST_SPEC "~[data]" EXTRA_ARGS --warn NoTests)
# the tests of the shared data set ([data]): without the data they end with code 77, which ctest
# reports as a skip, never a pass (and in CI, CI=true, they fail: tests/test_opensim.cpp, haveTrial)
catch_discover_tests(hexo_tests TEST_SPEC "[data]" EXTRA_ARGS --warn NoTests
                     PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT HEXO_SKIP_RETURN_CODE=77)

# The installed package works for a downstream CMake project.
add_test(NAME install_and_consume
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 300)

# The URDFs in models/ are what their generator writes.
add_test(NAME models_match_generator COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/models_test.sh ${PROJECT_SOURCE_DIR})

# The command-line tool (exit codes, messages, output files).
if(HEXO_BUILD_APPS)
  # in three parts that ctest -j runs side by side (under the sanitizers the whole took over 3 minutes):
  # 1 the commands and hexo verify, 2 the OpenSim files and the solver options, 3 bad input, outputs,
  # pictures and hexo model
  foreach(part 1 2 3)
    add_test(NAME cli_${part} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:hexo_cli> ${CMAKE_CURRENT_BINARY_DIR}/cli_test_${part}
                                      ${PROJECT_SOURCE_DIR}/../shared/data ${PROJECT_SOURCE_DIR}/models ${part})
    set_tests_properties(cli_${part} PROPERTIES TIMEOUT 300)
  endforeach()
  # exo modes, design parameters and hexo sweep (docs/design_studies.md)
  # (in two parts that ctest -j runs side by side: the verifying sweep runs the forward model)
  add_test(NAME cli_design COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/design_test.sh $<TARGET_FILE:hexo_cli> ${CMAKE_CURRENT_BINARY_DIR}/design_test main)
  add_test(NAME cli_design_verify COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/design_test.sh $<TARGET_FILE:hexo_cli> ${CMAKE_CURRENT_BINARY_DIR}/design_test_verify verify)
  set_tests_properties(cli_design cli_design_verify PROPERTIES TIMEOUT 300 ENVIRONMENT "${HEXO_TEST_ENV}")  # the plots: fontconfig's leaks (lsan.supp)
  # the shared data set that the cli test's OpenSim part needs: a skip when it is absent (and a
  # failure in CI, CI=true, which has it), so that a cli pass without it does not read as complete
  add_test(NAME cli_opensim_data COMMAND bash -c "if [ -f \"$1\" ]; then exit 0; fi; echo \"SKIP: no shared data at $1\"; [ \"$CI\" = true ] && exit 1; exit 77"
                                    _ ${PROJECT_SOURCE_DIR}/../shared/data/opensim_gait10dof_subject01_walk/IK/subject01_walk_IK.mot)
  set_tests_properties(cli_opensim_data PROPERTIES SKIP_RETURN_CODE 77)
  # the Python scripts' interpreter: Debian's, which has the NumPy that setup.sh installs (as setup.sh
  # takes it), so that another python3 earlier on the PATH (pyenv's, without NumPy) does not fail them
  if(EXISTS /usr/bin/python3)
    set(hexo_test_python_default /usr/bin/python3)
  else()
    set(hexo_test_python_default python3)
  endif()
  set(HEXO_TEST_PYTHON "${hexo_test_python_default}" CACHE STRING "Python 3 with NumPy for the tests' scripts")
  # A subject file from an OpenSim model, against the trial's own listing of it.
  add_test(NAME osim_to_subject COMMAND ${HEXO_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/osim_test.py ${PROJECT_SOURCE_DIR}
                                        ${PROJECT_SOURCE_DIR}/../shared/data $<TARGET_FILE:hexo_cli> ${CMAKE_CURRENT_BINARY_DIR}/osim_test)
  set_tests_properties(osim_to_subject PROPERTIES SKIP_RETURN_CODE 77)
  # A cycle-normalised recording built from the shared trial, a model from stature and body mass only,
  # against OpenSim's inverse dynamics (docs/validation.md, "A cycle-normalised recording").
  add_test(NAME cycle_normalised_winter COMMAND ${HEXO_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cycle_normalised_test.py ${PROJECT_SOURCE_DIR}
                                                ${PROJECT_SOURCE_DIR}/../shared/data $<TARGET_FILE:hexo_cli> ${CMAKE_CURRENT_BINARY_DIR}/cycle_normalised)
  set_tests_properties(cycle_normalised_winter PROPERTIES SKIP_RETURN_CODE 77)
  # The residual reduction's torso from one cycle's force plates, the other cycle's kinematics-only
  # moments with it, against OpenSim's (docs/model.md, "The residual reduction's torso").
  add_test(NAME residual_torso COMMAND ${HEXO_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/residual_torso_test.py ${PROJECT_SOURCE_DIR}
                                       ${PROJECT_SOURCE_DIR}/../shared/data $<TARGET_FILE:hexo_cli> ${CMAKE_CURRENT_BINARY_DIR}/residual_torso)
  set_tests_properties(residual_torso PROPERTIES SKIP_RETURN_CODE 77)
  if(HEXO_SANITIZE)
    set_tests_properties(cli_1 cli_2 cli_3 osim_to_subject cycle_normalised_winter residual_torso PROPERTIES ENVIRONMENT "${HEXO_TEST_ENV}")
  endif()
  # hexo id's peak memory per sample (docs/performance.md, "Memory"): the slope of its peak resident
  # memory between two lengths of the default gait stays within 0.5 KiB (issue 15; before the
  # kinematics were evaluated rather than stored it was 1.4). Not under the sanitizers, whose shadow
  # memory and quarantine grow with every allocation.
  if(NOT HEXO_SANITIZE)
    add_test(NAME peak_memory_per_sample COMMAND ${HEXO_TEST_PYTHON} ${PROJECT_SOURCE_DIR}/bench/peak_memory.py $<TARGET_FILE:hexo_cli>
                                                 10000 60000 --no-figures --max-kib-per-sample 0.5)
  endif()
endif()

# Pictures (plots, renders, animation): apart, so that the main test binary needs no OSMesa or cairo.
add_executable(hexo_picture_tests test_pictures.cpp)
target_link_libraries(hexo_picture_tests PRIVATE hexo hexo_pictures PNG::PNG GIF::GIF Catch2::Catch2WithMain)
target_compile_options(hexo_picture_tests PRIVATE ${HEXO_WARNINGS})
target_compile_definitions(hexo_picture_tests PRIVATE
  HEXO_TEST_MODEL="${PROJECT_SOURCE_DIR}/models/human_exo.urdf"
  HEXO_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
if(HEXO_SANITIZE)
  catch_discover_tests(hexo_picture_tests EXTRA_ARGS --warn NoTests PROPERTIES ENVIRONMENT "${HEXO_TEST_ENV}")
else()
  catch_discover_tests(hexo_picture_tests EXTRA_ARGS --warn NoTests)
endif()
