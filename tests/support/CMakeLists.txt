# Helpers shared by the suites: a forked child under resource limits, the
# write-fault check every writer's suite runs, and files that claim huge sizes.
add_library(th_test_support STATIC limited_child.cpp write_faults.cpp huge_claims.cpp)
target_include_directories(th_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
			   ${CMAKE_CURRENT_SOURCE_DIR}/../platform)
target_link_libraries(th_test_support PUBLIC th::platform GTest::gtest
		      PRIVATE nlohmann_json::nlohmann_json)
th_warnings(th_test_support)
