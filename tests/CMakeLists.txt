find_package(GTest REQUIRED)
include(GoogleTest)

function(smc_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE smc_cases GTest::gtest GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${SMC_WARNINGS} ${SMC_TEST_OPT})
  target_compile_definitions(${name} PRIVATE SMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             SMC_BINARY="$<TARGET_FILE:smc>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# Where each test runs (docs/build-time.md, "Which tests run where"):
# - end-to-end: the shipped `smc` and every case against its regression
#   baseline; in every build;
# - unit (SMC_UNIT_TESTS): the GoogleTest suites of the libraries; the sanitize
#   preset runs them under ASan + UBSan, the default preset does not build them;
# - toolchain (SMC_TOOLCHAIN_TESTS): checks whose work is done by another
#   compiler, an emulator or Python (firmware in QEMU, the bare-metal compile,
#   the layering and compile-fail checks, the installed package, the Python
#   module and outputs); the default preset only.
smc_test(test_regression test_regression.cpp)
smc_test(test_cli test_cli.cpp)
add_dependencies(test_cli smc)
smc_test(test_cli_safety test_cli_safety.cpp)
add_dependencies(test_cli_safety smc)
smc_test(test_tune test_tune.cpp)  # smc tune on the cases (docs/synthesis.md)
add_dependencies(test_tune smc)
# These two drive the smc command, which is what a sanitized build checks;
# their own code only starts it and reads its files, so it is compiled
# without the sanitizers' instrumentation (about 35 s less of the sanitize
# build, docs/build-time.md; a no-op in a build without sanitizers).
target_compile_options(test_cli PRIVATE -fno-sanitize=all)
target_compile_options(test_cli_safety PRIVATE -fno-sanitize=all)
target_compile_options(test_tune PRIVATE -fno-sanitize=all)

if(SMC_UNIT_TESTS)
  smc_test(test_core test_core.cpp)
  smc_test(test_model test_model.cpp)
  smc_test(test_control test_control.cpp alloc_counter.cpp)
  target_compile_definitions(test_control PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  smc_test(test_sim test_sim.cpp)
  smc_test(test_integrators test_integrators.cpp)
  smc_test(test_controllers test_controllers.cpp alloc_counter.cpp)
  target_compile_definitions(test_controllers PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  smc_test(test_cases test_cases.cpp)
  smc_test(test_scenario test_scenario.cpp)
  smc_test(test_grf test_grf.cpp)
  smc_test(test_design test_design.cpp)
  smc_test(test_synthesis test_synthesis.cpp)  # the solvers of smc tune: NLopt, SDPA
  target_link_libraries(test_synthesis PRIVATE smc_synthesis)
  # The interval scalar against Arb's rigorous balls (Debian libflint-arb-dev: the
  # tests' oracle only), and the certifier on conditions with analytic answers.
  find_library(ARB_LIBRARY NAMES flint-arb arb REQUIRED)
  find_library(FLINT_LIBRARY NAMES flint REQUIRED)
  smc_test(test_certify test_certify.cpp)
  target_link_libraries(test_certify PRIVATE ${ARB_LIBRARY} ${FLINT_LIBRARY})
  smc_test(test_slicot test_slicot.cpp)
  target_include_directories(test_slicot PRIVATE ${PROJECT_SOURCE_DIR}/src/design)  # slicot.hpp
  target_link_libraries(test_slicot PRIVATE ${SLICOT_LIBRARY})  # SB01BD as the battery's reference
  smc_test(test_ch6 test_ch6.cpp alloc_counter.cpp)
  smc_test(test_ch7 test_ch7.cpp)
  smc_test(test_ch8 test_ch8.cpp alloc_counter.cpp)
  smc_test(test_fuzz_regressions fuzz/test_fuzz_regressions.cpp fuzz/fuzz_one.cpp)
  target_include_directories(test_fuzz_regressions PRIVATE fuzz)
  # The float controller in the host's closed loop, and the controller tape.
  smc_test(test_float_controller test_float_controller.cpp)
endif()

if(SMC_TOOLCHAIN_TESTS)
  add_test(NAME baremetal_cortex_m3
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/baremetal/check.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/baremetal)
  set_tests_properties(baremetal_cortex_m3 PROPERTIES PASS_REGULAR_EXPRESSION "PASS: core")

  # trajectory.mat, figure formats and re-plotting, checked from Python
  # (Debian's python3-pytest and python3-scipy, with /usr/bin/python3)
  add_test(NAME python_outputs
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_outputs.py
                   --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-outputs)
  set_tests_properties(python_outputs PROPERTIES
                       ENVIRONMENT "SMC_BINARY=$<TARGET_FILE:smc>;SMC_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")

  # every public header through GCC (the presets build with clang)
  add_test(NAME gcc_headers
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gcc/check.sh ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/gcc)
  set_tests_properties(gcc_headers PROPERTIES PASS_REGULAR_EXPRESSION "PASS: g\\+\\+" COST 300)

  # cmake --install into a fresh prefix, then examples/pendulum built against it
  # with g++, the compiler most users have (the library itself may be clang's)
  find_program(SMC_EXAMPLE_CXX NAMES g++ REQUIRED)
  add_test(NAME install_package_example
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/check.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/install_check ${SMC_EXAMPLE_CXX} ${CMAKE_BUILD_TYPE}
                   "${CMAKE_CXX_FLAGS}" "${CMAKE_EXE_LINKER_FLAGS}")
  set_tests_properties(install_package_example PROPERTIES PASS_REGULAR_EXPRESSION "PASS: installed package" TIMEOUT 900)

  # the Python module (pybind11), tested from Python with pytest
  if(SMC_BUILD_PYTHON)
    add_test(NAME python_module
             COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_module.py
                     --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-module)
    set_tests_properties(python_module PROPERTIES
                         ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SMC_BINARY=$<TARGET_FILE:smc>;SMC_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
    # a plant given as Python functions under the library's GRF SMC (5.27)
    add_test(NAME python_plant
             COMMAND /usr/bin/python3 -m pytest -q -s -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_python_plant.py
                     --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-plant)
    set_tests_properties(python_plant PROPERTIES
                         ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
  endif()

  add_test(NAME decentralised_compile_fail
           COMMAND ${CMAKE_COMMAND} -E env CXX=${CMAKE_CXX_COMPILER}
                   bash ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/check.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/compile_fail)
  set_tests_properties(decentralised_compile_fail PROPERTIES PASS_REGULAR_EXPRESSION "PASS: reading")

  # smc sweep end to end: determinism over threads and MPI ranks, --sample,
  # resume after SIGKILL / SIGINT / a lost MPI rank, bad arguments (docs/sweeps.md)
  add_test(NAME sweep_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/check.sh $<TARGET_FILE:smc>
                                  ${CMAKE_CURRENT_BINARY_DIR}/sweep_cli)
  set_tests_properties(sweep_cli PROPERTIES TIMEOUT 600)
  add_test(NAME layering COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layering/check.sh ${CMAKE_CXX_COMPILER} ${SMC_LAYER_ROOTS})
  set_tests_properties(layering PROPERTIES PASS_REGULAR_EXPRESSION "PASS: layers" COST 200)

  # Host-in-the-loop replay on a Cortex-M3 in QEMU (docs/firmware.md): the
  # exported firmware of each law, in double and in float, replays the host's
  # controller tape; tools/compare_tape.py compares every output: double bit
  # for bit (any differing output fails), float within 1e-3 + 1e-3 |host|.
  # Each test prints flash, RAM, stack and instructions per step.
  # (and the super-twisting law on the chapter-5 robot, docs/super-twisting.md)
  foreach(fw_case IN ITEMS "ch4;wmr-ch4-circle-hw" "ch5;wmr-ch5-lemniscate-uncertain" "ch5_sta;wmr-ch5-lemniscate-sta")
    list(GET fw_case 0 tag)
    list(GET fw_case 1 name)
    add_test(NAME firmware_${tag}_double
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/firmware/replay.sh $<TARGET_FILE:smc> ${PROJECT_SOURCE_DIR}
                     ${CMAKE_CURRENT_BINARY_DIR}/firmware/${tag}_double ${name} double --exact)
    add_test(NAME firmware_${tag}_float
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/firmware/replay.sh $<TARGET_FILE:smc> ${PROJECT_SOURCE_DIR}
                     ${CMAKE_CURRENT_BINARY_DIR}/firmware/${tag}_float ${name} float --rtol 1e-3 --atol 1e-3)
    set_tests_properties(firmware_${tag}_double firmware_${tag}_float PROPERTIES TIMEOUT 900 COST 200)
  endforeach()
  # Processor-in-the-loop, closed loop (docs/firmware.md): the law in QEMU, the
  # plant on the host, one exchange per sample (smc run CASE --pil cortex-m3):
  # in double the trajectory equals the host's sampled run bit for bit; in
  # float within 1e-2 of each column's scale; and the refusals.
  foreach(pil_case IN ITEMS "ch4;wmr-ch4-circle-hw;double" "ch5;wmr-ch5-lemniscate-uncertain;double"
                            "ch5_sta;wmr-ch5-lemniscate-sta;double" "ch5_sta;wmr-ch5-lemniscate-sta;float")
    list(GET pil_case 0 tag)
    list(GET pil_case 1 name)
    list(GET pil_case 2 precision)
    add_test(NAME pil_${tag}_${precision}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/firmware/pil.sh $<TARGET_FILE:smc>
                     ${CMAKE_CURRENT_BINARY_DIR}/pil/${tag}_${precision} ${name} ${precision})
    set_tests_properties(pil_${tag}_${precision} PROPERTIES TIMEOUT 600 COST 100)
  endforeach()
  add_test(NAME pil_refusals COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/firmware/pil.sh $<TARGET_FILE:smc>
                                     ${CMAKE_CURRENT_BINARY_DIR}/pil/refusals --errors)
  set_tests_properties(pil_refusals PROPERTIES TIMEOUT 300)
  # One replay test: replay.sh ARGS..., TIMEOUT 900.
  function(smc_firmware_test name case_name)
    add_test(NAME ${name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/firmware/replay.sh $<TARGET_FILE:smc> ${PROJECT_SOURCE_DIR}
                     ${CMAKE_CURRENT_BINARY_DIR}/firmware/${name} ${case_name} ${ARGN})
    set_tests_properties(${name} PROPERTIES TIMEOUT 900 COST 200)
  endfunction()
  # the generic GRF SMC on the state (firmware/laws/grf_state.hpp): double only,
  # bit for bit (the plug-in's is replayed by install_package_example)
  smc_firmware_test(firmware_cart_pole_double cart-pole double --exact)
  # the double integrator's (3.14) (firmware/laws/double_integrator.hpp), in the
  # boundary-layer case: double, bit for bit
  smc_firmware_test(firmware_double_integrator_double double-integrator-bl double --set sim.Ts=0.005 --exact)
  # the decentralised laws, one image per subsystem, each reading its own state
  # only, every output of each bit for bit: chapter 7's (7.31), chapter 6's
  # (6.28) for the six-car platoon and the CSTR (its Xi_ii through
  # smc::math::exp), chapter 8's (8.33) (its model through smc::math::tan, ...)
  smc_firmware_test(firmware_ch7_subsystems_double grf-interconnected3 double
                    --set sim.T=5 --set sim.Ts=0.005 --subsystems 3 --exact)
  smc_firmware_test(firmware_platoon_vehicles_double ahs-platoon6 double
                    --set sim.T=3 --set sim.Ts=0.005 --subsystems 6 --exact)
  smc_firmware_test(firmware_cstr_tanks_double cstr double --set sim.T=0.2 --set sim.Ts=0.001 --subsystems 3 --exact)
  smc_firmware_test(firmware_ch8_cars_double ch8-platoon3 double --set sim.T=0.5 --set sim.Ts=0.001 --subsystems 3 --exact)
endif()
