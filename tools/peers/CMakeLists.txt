# set_peers: Embree 3 against SET, the octree and brute force on the same primary rays.
# Embree 3 is found by the top-level CMakeLists.txt, which adds this folder only then.
add_executable(set_peers set_peers.cpp)
target_link_libraries(set_peers PRIVATE set_common embree)
set_target_properties(set_peers PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
