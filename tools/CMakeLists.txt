add_library(dihedra_cli STATIC common/cli.cpp)
add_library(dihedra::cli ALIAS dihedra_cli)
target_include_directories(dihedra_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dihedra_cli PUBLIC dihedra::core dihedra_cli11 fmt::fmt)

# The summary printer shared by the tools that describe a field.
add_library(dihedra_field_report STATIC common/field_report.cpp)
add_library(dihedra::field_report ALIAS dihedra_field_report)
target_link_libraries(dihedra_field_report PUBLIC dihedra::cli dihedra::angles)

# One folder per executable; each is a thin front over one module.
file(GLOB dihedra_tool_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${dihedra_tool_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
