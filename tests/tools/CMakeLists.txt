# Tool-level tests: run the built executables as a user would, through a shell.
dihedra_add_test(tools_cli SOURCES tools_cli_test.cpp DEPS dihedra::format)
