dihedra_add_tool(angles-flatten SOURCES main.cpp DEPS dihedra::flatten dihedra::reconstruct dihedra::format)
