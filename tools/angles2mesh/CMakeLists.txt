dihedra_add_tool(angles2mesh SOURCES main.cpp DEPS dihedra::reconstruct dihedra::apps dihedra::format)
