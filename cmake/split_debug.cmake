# Run by `cmake --install`: moves the debug information of the installed smc
# tool, libsmc_cases.so and the Python module into FILE.debug under a .debug
# folder beside each (gdb looks there through the file's .gnu_debuglink), so
# the prefix holds only the code (about a third of the size with -g1).
# SMC_OBJCOPY, SMC_LIBDIR and SMC_BINDIR are set by the install(CODE) before.
if(NOT SMC_OBJCOPY OR NOT EXISTS "${SMC_OBJCOPY}")
  message(STATUS "split_debug: no objcopy; the debug information stays in the binaries")
  return()
endif()
set(_root "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}")
file(GLOB _files "${_root}/${SMC_BINDIR}/smc" "${_root}/${SMC_LIBDIR}/libsmc_cases.so"
     "${_root}/${SMC_LIBDIR}/python3*/dist-packages/smc.*.so")
foreach(f IN LISTS _files)
  get_filename_component(_dir "${f}" DIRECTORY)
  get_filename_component(_name "${f}" NAME)
  file(MAKE_DIRECTORY "${_dir}/.debug")
  set(_dbg "${_dir}/.debug/${_name}.debug")
  execute_process(COMMAND "${SMC_OBJCOPY}" --only-keep-debug "${f}" "${_dbg}" RESULT_VARIABLE r1)
  if(r1 EQUAL 0)
    # --add-gnu-debuglink names the file; gdb looks for it in DIR/.debug
    execute_process(COMMAND "${SMC_OBJCOPY}" --strip-debug "--add-gnu-debuglink=${_dbg}" "${f}" RESULT_VARIABLE r2)
  endif()
  if(NOT r1 EQUAL 0 OR NOT r2 EQUAL 0)
    message(WARNING "split_debug: ${f}: objcopy failed; its debug information stays in it")
    file(REMOVE "${_dbg}")
  else()
    message(STATUS "Split debug information: ${_dbg}")
  endif()
endforeach()
