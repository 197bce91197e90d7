cmake_minimum_required(VERSION 3.25)
project(smc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SMC_BUILD_TESTS "Build the tests" ON)
option(SMC_UNIT_TESTS "With SMC_BUILD_TESTS: the GoogleTest suites of the libraries (preset sanitize runs them; preset default does not build them)" ON)
option(SMC_TOOLCHAIN_TESTS "With SMC_BUILD_TESTS: the checks done by another compiler, QEMU or Python (preset default only)" ON)
option(SMC_BUILD_BENCH "Build the benchmarks" ON)
option(SMC_BUILD_FUZZ "Build the libFuzzer harness (clang; preset sanitize)" OFF)
set(SMC_TEST_OPT "" CACHE STRING "Optimisation flag of the test programs only, e.g. -O1 (preset default); empty: the build type's")
option(SMC_WERROR "Treat warnings as errors (the presets turn it on; a build of your own with another compiler only warns)" OFF)
option(SMC_LAYER_CHECKS "Compile every header of each layer against that layer alone (smc_layer_check_L); preset sanitize leaves it to preset default" ON)
option(SMC_BUILD_PYTHON "Build the Python module smc (pybind11) into build/<preset>/python" ON)
set(SMC_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for (Debian's, with numpy)")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)            # Odeint, header-only
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
include(GNUInstallDirs)

set(SMC_WARNINGS -Wall -Wextra -Wpedantic -Wshadow)
if(SMC_WERROR)
  list(APPEND SMC_WARNINGS -Werror)
endif()

# ---- the layers (DESIGN.md): one target each, dependence points down ----
# Each layer's include root is a tree of symbolic links in the build folder
# holding only its own headers and those of the layers below it, so a header
# that includes a layer above its own does not compile: `smc_layer_check_L`
# compiles every header of layer L against smc::L alone.
set(SMC_LAYERS core model control design sim)
set(SMC_LAYER_ROOTS ${PROJECT_BINARY_DIR}/layers)
set(_below "")
foreach(layer IN LISTS SMC_LAYERS)
  list(APPEND _below ${layer})
  file(MAKE_DIRECTORY ${SMC_LAYER_ROOTS}/${layer}/smc)
  foreach(dep IN LISTS _below)
    if(NOT EXISTS ${SMC_LAYER_ROOTS}/${layer}/smc/${dep})
      file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/smc/${dep} ${SMC_LAYER_ROOTS}/${layer}/smc/${dep} SYMBOLIC)
    endif()
  endforeach()
endforeach()

function(smc_header_layer layer)  # smc_header_layer(model core): INTERFACE target smc_model on smc_core
  add_library(smc_${layer} INTERFACE)
  add_library(smc::${layer} ALIAS smc_${layer})
  target_include_directories(smc_${layer} INTERFACE $<BUILD_INTERFACE:${SMC_LAYER_ROOTS}/${layer}>
                                                    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(smc_${layer} INTERFACE ${ARGN})
  set_target_properties(smc_${layer} PROPERTIES EXPORT_NAME ${layer})
endfunction()
# smc/version.hpp (SMC_VERSION_STRING): generated, on the lowest layer
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/include/smc/version.hpp @ONLY)
smc_header_layer(core Eigen3::Eigen)   # core/, model/, control/ build for bare metal:
target_include_directories(smc_core INTERFACE $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/include>)
target_compile_features(smc_core INTERFACE cxx_std_20)  # every user of the package compiles C++20
# No SIMD in Eigen, for the whole toolkit: the Cortex-M3 has none, and
# Eigen's vectorised products and reductions sum in another order than its
# scalar ones, so the host's controller would differ from the firmware's in
# the last bit (docs/firmware.md). Set on the lowest layer, so every
# translation unit sees the same Eigen (one definition rule).
target_compile_definitions(smc_core INTERFACE EIGEN_DONT_VECTORIZE)
# No fused multiply-add either: GCC and clang contract a * b + c into one
# rounding wherever the target has an FMA (-march=native, -mfma, an x86-64-v3
# distribution), and the firmware's soft-float rounds twice. On the interface
# of the lowest layer, so the cases, the plug-ins and the tests built against
# the package all compile the laws as the firmware does (test_core checks it).
target_compile_options(smc_core INTERFACE -ffp-contract=off)
smc_header_layer(model smc_core)       # no heap, no exceptions, no I/O
smc_header_layer(control smc_model)
smc_header_layer(design smc_control fmt::fmt)  # host-only (dynamic sizes, DesignError, messages)
# The SLICOT-backed linear design tools (place, lyap, care, lqr): Debian's
# libslicot-dev (SLICOT 5.0; it links LAPACK, BLAS and libgfortran itself).
find_library(SLICOT_LIBRARY NAMES slicot REQUIRED)
add_library(SLICOT::slicot UNKNOWN IMPORTED)  # smcConfig.cmake defines it the same way
set_target_properties(SLICOT::slicot PROPERTIES IMPORTED_LOCATION ${SLICOT_LIBRARY})
# The certifier (branch and bound on the interval scalar, design/certify.hpp)
# is compiled once here too: every case links it, none instantiates it.
find_package(Threads REQUIRED)
add_library(smc_design_linear STATIC src/design/linear.cpp src/design/certify.cpp)
set_target_properties(smc_design_linear PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME design_linear)
target_include_directories(smc_design_linear PUBLIC $<BUILD_INTERFACE:${SMC_LAYER_ROOTS}/design>
                                                    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(smc_design_linear PUBLIC smc_control fmt::fmt Threads::Threads PRIVATE SLICOT::slicot)
target_compile_options(smc_design_linear PRIVATE ${SMC_WARNINGS})
target_link_libraries(smc_design INTERFACE smc_design_linear)
# The solvers of smc tune (design/synthesis.hpp): NLopt (libnlopt-cxx-dev) for
# the search over a box, SDPA (libsdpa-dev) for the linear matrix inequalities.
# SDPA needs MUMPS, whose sequential build carries a stub MPI (libmpiseq:
# MPI_Comm_rank and friends): in the smc process those stubs would take the
# place of OpenMPI's (every rank of `mpirun smc sweep` saw itself as rank 0).
# So SDPA, MUMPS and the stub MPI are linked from their static archives into
# this one shared library with --exclude-libs,ALL: none of their symbols is
# exported, MUMPS keeps its stubs, and smc's MPI is OpenMPI's.
# (libnlopt_cxx, by name: its CMake package and the C library's are both called NLopt)
find_library(NLOPT_CXX_LIBRARY NAMES nlopt_cxx REQUIRED)
find_path(NLOPT_INCLUDE_DIR nlopt.hpp REQUIRED)
find_library(SDPA_LIBRARY NAMES libsdpa.a REQUIRED)
foreach(_lib dmumps_seq mumps_common_seq mpiseq_seq pord_seq)
  string(TOUPPER ${_lib} _var)
  find_library(${_var}_ARCHIVE NAMES lib${_lib}.a REQUIRED)
  list(APPEND SMC_SDPA_ARCHIVES ${${_var}_ARCHIVE})
endforeach()
find_library(SCOTCH_LIBRARY NAMES scotch REQUIRED)
find_library(BLAS_LIBRARY NAMES blas REQUIRED)
find_library(ESMUMPS_LIBRARY NAMES esmumps REQUIRED)
find_library(GFORTRAN_LIBRARY NAMES gfortran libgfortran.so.5 REQUIRED
             HINTS /usr/lib/gcc/x86_64-linux-gnu/12 /usr/lib/x86_64-linux-gnu)
add_library(smc_synthesis SHARED src/design/synthesis.cpp)
target_link_libraries(smc_synthesis PUBLIC smc_design
                      PRIVATE ${NLOPT_CXX_LIBRARY} -Wl,--exclude-libs,ALL ${SDPA_LIBRARY} ${SMC_SDPA_ARCHIVES}
                              ${SCOTCH_LIBRARY} ${ESMUMPS_LIBRARY} smc::lapack ${BLAS_LIBRARY} ${GFORTRAN_LIBRARY})
target_include_directories(smc_synthesis PRIVATE ${NLOPT_INCLUDE_DIR})
target_compile_options(smc_synthesis PRIVATE ${SMC_WARNINGS})

# ---- smc::sim: simulation engine and output files ----
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)  # trajectory.mat (--format mat)
add_library(smc_sim STATIC src/sim/sample.cpp src/sim/simulate.cpp src/sim/output.cpp src/sim/output_mat.cpp src/sim/controller_tape.cpp
                    src/sim/banded_lu.cpp)
add_library(smc::sim ALIAS smc_sim)
set_target_properties(smc_sim PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME sim)  # PIC: linked into libsmc_cases.so
target_include_directories(smc_sim PUBLIC $<BUILD_INTERFACE:${SMC_LAYER_ROOTS}/sim>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# LAPACK (with SLICOT: libslicot-dev depends on liblapack-dev): the banded LU of rosenbrock4
find_library(LAPACK_LIBRARY NAMES lapack REQUIRED)
add_library(smc::lapack UNKNOWN IMPORTED)  # smcConfig.cmake defines it the same way
set_target_properties(smc::lapack PROPERTIES IMPORTED_LOCATION ${LAPACK_LIBRARY})
target_link_libraries(smc_sim PUBLIC smc_design Boost::headers fmt::fmt nlohmann_json::nlohmann_json PRIVATE PkgConfig::MATIO smc::lapack)
target_compile_options(smc_sim PRIVATE ${SMC_WARNINGS})

# every header of a layer, compiled against that layer's target alone
# (the same compiler in both presets: the sanitize build would only repeat it)
if(SMC_LAYER_CHECKS)
foreach(layer IN LISTS SMC_LAYERS)
  file(GLOB _hdrs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/smc/${layer}/*.hpp)
  set(_src ${PROJECT_BINARY_DIR}/generated/layer_check_${layer}.cpp)
  set(_text "// generated: every header of smc/${layer}, against smc::${layer} only\n")
  foreach(h IN LISTS _hdrs)
    get_filename_component(_n ${h} NAME)
    string(APPEND _text "#include \"smc/${layer}/${_n}\"\n")
  endforeach()
  file(CONFIGURE OUTPUT ${_src} CONTENT "${_text}")
  add_library(smc_layer_check_${layer} OBJECT ${_src})
  target_link_libraries(smc_layer_check_${layer} PRIVATE smc_${layer})
  target_compile_options(smc_layer_check_${layer} PRIVATE ${SMC_WARNINGS})
endforeach()
endif()

# ---- case studies and scenario files ----
# every cases/*.yaml is a built-in case (globbed: adding one needs no edit here)
file(GLOB SMC_CASE_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cases/*.yaml)
set(SMC_CASES)
foreach(f IN LISTS SMC_CASE_FILES)
  get_filename_component(c ${f} NAME_WLE)
  list(APPEND SMC_CASES ${c})
endforeach()
set(SMC_EMBEDDED ${PROJECT_BINARY_DIR}/generated/embedded_cases.cpp)
string(REPLACE ";" "," SMC_CASES_CSV "${SMC_CASES}")
add_custom_command(
  OUTPUT ${SMC_EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SMC_EMBEDDED} -DSRC_DIR=${PROJECT_SOURCE_DIR}
          -DCASES=${SMC_CASES_CSV} -P ${PROJECT_SOURCE_DIR}/tools/embed.cmake
  DEPENDS ${SMC_CASE_FILES} ${PROJECT_SOURCE_DIR}/tools/plot_case.py ${PROJECT_SOURCE_DIR}/tools/plot_sweep.py
          ${PROJECT_SOURCE_DIR}/tools/embed.cmake
  COMMENT "Embedding case files and the plot script"
  VERBATIM)
# Generated by a target of its own, which depends on nothing: a custom
# command of smc_cases itself would wait until smc_sim and smc_design_linear
# are built (CMake orders a target's custom commands after its dependencies),
# and every case object waits for it (36 s of a fresh build with at most 3
# jobs, docs/build-time.md).
add_custom_target(smc_embed_cases DEPENDS ${SMC_EMBEDDED})
# A shared library: every case file is linked in whole, so its
# SMC_REGISTER_SYSTEM registrar runs (a static archive would drop the
# unreferenced ones), and it is linked once: as an object library its code
# and debug information (about 250 MB with -g) were copied into the smc tool
# and into every test executable, 16 GB for the builds of
# scripts/test.sh. The case sources are globbed too: a system is one .cpp in
# cases/.
file(GLOB SMC_CASE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cases/*.cpp)
# ninja (1.11) starts ready jobs in the order of the build file: reversed, the
# two largest units (wmr_ch5, wmr_ch4) start first instead of last, and the
# small ones fill the end of the build.
list(REVERSE SMC_CASE_SOURCES)
add_library(smc_cases SHARED ${SMC_CASE_SOURCES} ${SMC_EMBEDDED})
add_library(smc::cases ALIAS smc_cases)
# Exported as smc::cases: the registry, parameter, scenario and verify headers
# a plug-in includes as <smc/cases/registry.hpp> (installed in include/smc/cases;
# in the build tree smc/cases is a link to cases/).
set(SMC_CASES_PUBLIC_HEADERS registry.hpp params.hpp scenario.hpp verify_report.hpp switching_from.hpp sweep.hpp)
file(MAKE_DIRECTORY ${SMC_LAYER_ROOTS}/cases/smc)
if(NOT EXISTS ${SMC_LAYER_ROOTS}/cases/smc/cases)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/cases ${SMC_LAYER_ROOTS}/cases/smc/cases SYMBOLIC)
endif()
target_include_directories(smc_cases PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/cases>
                                            $<BUILD_INTERFACE:${SMC_LAYER_ROOTS}/cases>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(smc_cases PROPERTIES EXPORT_NAME cases)
target_link_libraries(smc_cases PUBLIC smc_sim yaml-cpp PRIVATE ${CMAKE_DL_LIBS})
target_compile_options(smc_cases PRIVATE ${SMC_WARNINGS})
add_dependencies(smc_cases smc_embed_cases)

# ---- the smc command ----
# The firmware project of `smc export` (firmware/ and the bare-metal headers), embedded.
file(GLOB_RECURSE SMC_FIRMWARE_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/firmware/*)
file(GLOB SMC_BAREMETAL_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/smc/core/*.hpp
     ${PROJECT_SOURCE_DIR}/include/smc/control/*.hpp ${PROJECT_SOURCE_DIR}/include/smc/model/*.hpp)
set(SMC_EMBEDDED_FW ${PROJECT_BINARY_DIR}/generated/embedded_firmware.cpp)
add_custom_command(
  OUTPUT ${SMC_EMBEDDED_FW}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SMC_EMBEDDED_FW} -DSRC_DIR=${PROJECT_SOURCE_DIR}
          -P ${PROJECT_SOURCE_DIR}/tools/embed_firmware.cmake
  DEPENDS ${SMC_FIRMWARE_FILES} ${SMC_BAREMETAL_HEADERS} ${PROJECT_SOURCE_DIR}/tools/embed_firmware.cmake
  COMMENT "Embedding the firmware project"
  VERBATIM)
add_custom_target(smc_embed_firmware DEPENDS ${SMC_EMBEDDED_FW})  # (as smc_embed_cases: not after libsmc_cases.so)
add_executable(smc apps/smc/main.cpp apps/smc/run.cpp apps/smc/sweep.cpp apps/smc/export.cpp apps/smc/compare.cpp apps/smc/pil.cpp
                   apps/smc/tune.cpp ${SMC_EMBEDDED_FW})
target_link_libraries(smc PRIVATE smc_cases smc_synthesis CLI11::CLI11)
# smc sweep over MPI ranks (mpirun -n K smc sweep ...): Debian's OpenMPI, when installed
option(SMC_MPI "smc sweep over MPI ranks (OpenMPI's libopenmpi-dev), when found" ON)
if(SMC_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only (no deprecated C++ bindings)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(MPI_CXX_FOUND)
  target_compile_definitions(smc PRIVATE SMC_HAVE_MPI)
  target_link_libraries(smc PRIVATE MPI::MPI_CXX)
  message(STATUS "smc sweep over MPI: on (${MPI_CXX_LIBRARIES})")
else()
  message(STATUS "smc sweep over MPI: off (no MPI found: apt-get install libopenmpi-dev openmpi-bin)")
endif()
add_dependencies(smc smc_embed_firmware)
target_compile_options(smc PRIVATE ${SMC_WARNINGS})

# ---- the Python module: import smc (PYTHONPATH=build/<preset>/python) ----
if(SMC_BUILD_PYTHON)
  set(PYBIND11_FINDPYTHON ON)
  set(Python_EXECUTABLE ${SMC_PYTHON_EXECUTABLE})
  find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.10 REQUIRED CONFIG)
  pybind11_add_module(smc_python MODULE python/smc_module.cpp python/py_plant.cpp)
  set_target_properties(smc_python PROPERTIES OUTPUT_NAME smc LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
  target_link_libraries(smc_python PRIVATE smc_cases)
  target_compile_options(smc_python PRIVATE ${SMC_WARNINGS})
  # cmake --install --prefix /usr/local puts it where Debian's python3 looks
  # (/usr/local/lib/python3.11/dist-packages), libsmc_cases.so two levels up
  set(SMC_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
  set_target_properties(smc_python PROPERTIES INSTALL_RPATH "$ORIGIN/../..")
  install(TARGETS smc_python LIBRARY DESTINATION ${SMC_PYTHON_INSTALL_DIR})
endif()

# ---- the CMake package: cmake --install BUILD --prefix P ----
# P/include/smc/{core,model,control,design,sim}, the libraries, the smc tool
# (with libsmc_cases.so beside it, found through its RPATH) and
# P/lib/cmake/smc/smcConfig.cmake: find_package(smc) gives smc::core,
# smc::model, smc::control, smc::design and smc::sim (examples/).
set_target_properties(smc PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS smc_core smc_model smc_control smc_design smc_design_linear smc_sim smc_cases EXPORT smcTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS smc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS smc_synthesis LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})  # smc's own (not in smcTargets)
install(DIRECTORY include/smc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/generated/include/smc/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/smc)
list(TRANSFORM SMC_CASES_PUBLIC_HEADERS PREPEND ${PROJECT_SOURCE_DIR}/cases/ OUTPUT_VARIABLE _case_hdrs)
install(FILES ${_case_hdrs} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/smc/cases)
# The plug-ins' directory searched by default (cases/plugins.cpp), and the
# CMake helper smc_add_system with the plug-in's entry point.
install(DIRECTORY DESTINATION ${CMAKE_INSTALL_LIBDIR}/smc/plugins)
install(FILES cmake/smcPlugin.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/smc)
# Debug information in separate files (LIBDIR/.debug, BINDIR/.debug; gdb
# finds them by the debug link): the installed binaries carry none.
install(CODE "set(SMC_OBJCOPY \"${CMAKE_OBJCOPY}\")\nset(SMC_LIBDIR ${CMAKE_INSTALL_LIBDIR})\nset(SMC_BINDIR ${CMAKE_INSTALL_BINDIR})" ALL_COMPONENTS)
install(SCRIPT cmake/split_debug.cmake ALL_COMPONENTS)
install(EXPORT smcTargets NAMESPACE smc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/smc)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/smcConfig.cmake.in ${PROJECT_BINARY_DIR}/smcConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/smc PATH_VARS CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/smcConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/smcConfig.cmake ${PROJECT_BINARY_DIR}/smcConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/smc)

if(SMC_BUILD_TESTS OR SMC_BUILD_FUZZ)
  enable_testing()
endif()
if(SMC_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(SMC_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(SMC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
