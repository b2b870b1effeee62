dihedra_add_tool(angles-edit SOURCES main.cpp DEPS dihedra::apps dihedra::field_report dihedra::format)
