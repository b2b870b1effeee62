# dihedra_add_module(NAME SOURCES... DEPS ... PRIVATE_DEPS ...)
# A module is a static library dihedra_<NAME> (alias dihedra::<NAME>) whose public headers
# live in include/dihedra/<NAME>/ next to its CMakeLists.txt.
function(dihedra_add_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(dihedra_${name} STATIC ${M_SOURCES})
  add_library(dihedra::${name} ALIAS dihedra_${name})
  target_include_directories(dihedra_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(dihedra_${name} PUBLIC ${M_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  target_compile_options(dihedra_${name} PRIVATE -Wall -Wextra -Wpedantic)
  set_target_properties(dihedra_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# dihedra_add_tool(NAME SOURCES... DEPS ...): an executable installed under bin/.
function(dihedra_add_tool name)
  cmake_parse_arguments(T "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE dihedra::cli dihedra_thread_defaults ${T_DEPS})
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wpedantic)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  install(TARGETS ${name} RUNTIME DESTINATION bin)
endfunction()

# dihedra_add_test(NAME SOURCES... DEPS ...): one doctest executable registered with ctest.
# Environment for every test: DIHEDRA_SHARED_DATA (real meshes, may be absent) and
# DIHEDRA_BIN (the tools), so tests can find both without guessing.
function(dihedra_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(test_${name} ${T_SOURCES})
  if(TARGET dihedra_check)
    add_dependencies(dihedra_check test_${name})
  endif()
  target_link_libraries(test_${name} PRIVATE dihedra_test_main dihedra_thread_defaults ${T_DEPS})
  target_compile_options(test_${name} PRIVATE -Wall -Wextra)
  set_target_properties(test_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  add_test(NAME ${name} COMMAND test_${name})
  set_tests_properties(${name} PROPERTIES
    # ctest -j runs suites side by side, each with OpenMP threads: passive waiting keeps idle
    # threads from spinning on cores another suite needs.
    ENVIRONMENT "DIHEDRA_SHARED_DATA=${DIHEDRA_SHARED_DATA};DIHEDRA_BIN=${PROJECT_BINARY_DIR}/bin;DIHEDRA_SOURCE=${PROJECT_SOURCE_DIR};OMP_WAIT_POLICY=PASSIVE"
    LABELS "${T_LABELS}")
endfunction()
