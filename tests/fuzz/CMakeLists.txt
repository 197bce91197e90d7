# The libFuzzer harness (preset `fuzz`: clang-14, -fsanitize=fuzzer,address,undefined).
# CTest runs it for about 60 s on the seed corpus (cases/*.yaml) plus the
# regression inputs, failing on any finding (crash, abort, leak, timeout).
add_executable(smc_fuzz fuzz_scenario.cpp fuzz_one.cpp)
target_link_libraries(smc_fuzz PRIVATE smc_cases)
target_compile_options(smc_fuzz PRIVATE ${SMC_WARNINGS})
target_link_options(smc_fuzz PRIVATE -fsanitize=fuzzer)

set(SMC_FUZZ_SECONDS 60 CACHE STRING "How long CTest fuzzes")
add_test(NAME fuzz_scenarios
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh $<TARGET_FILE:smc_fuzz> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/work ${SMC_FUZZ_SECONDS})
# COST: CTest starts it first, so its 60 s on one core overlap the rest of the
# suite on the other instead of ending the run alone
set_tests_properties(fuzz_scenarios PROPERTIES TIMEOUT 600 COST 1000)
