dihedra_add_tool(mesh-generate SOURCES main.cpp DEPS dihedra::apps dihedra::format)
