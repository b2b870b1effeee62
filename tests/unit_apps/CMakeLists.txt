dihedra_add_test(unit_apps SOURCES edit_test.cpp DEPS dihedra::apps)
