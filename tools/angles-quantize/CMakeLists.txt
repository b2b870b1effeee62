dihedra_add_tool(angles-quantize SOURCES main.cpp DEPS dihedra::apps dihedra::format)
