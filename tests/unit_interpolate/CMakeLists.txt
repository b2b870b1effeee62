# Shape interpolation (Sec. 5.2), prescriptions from text, generated poses, and the tools that
# run them (angles-edit interpolate/prescribe, mesh-generate, angles2mesh --compare/--table).
dihedra_add_test(unit_interpolate
  SOURCES interpolate_test.cpp prescribe_test.cpp generate_test.cpp tools_test.cpp
  DEPS dihedra::apps dihedra::format fmt::fmt)
foreach(tool angles-edit angles-flatten angles2mesh mesh-generate mesh2angles)
  if(TARGET ${tool})
    add_dependencies(test_unit_interpolate ${tool})
  endif()
endforeach()
