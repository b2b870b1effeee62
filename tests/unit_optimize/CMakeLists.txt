# Mesh optimization with a fixed boundary (Sec. 5.4): tangled generated meshes come back
# untangled with the same connectivity and boundary.
dihedra_add_test(unit_optimize SOURCES optimize_test.cpp DEPS dihedra::apps dihedra::flatten dihedra::reconstruct dihedra::angles dihedra::format)
