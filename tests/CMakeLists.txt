include(GoogleTest)
# One executable per test file; each test is registered with CTest individually.
file(GLOB MMREL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${MMREL_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE mmrel_mc nlohmann_json::nlohmann_json GTest::gtest_main mmrel_warnings)
  target_compile_definitions(${name} PRIVATE MMREL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             MMREL_CLI="$<TARGET_FILE:mmrel>")
  add_dependencies(${name} mmrel)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# Research code links an installed mmrel with find_package(mmrel): install into the build tree, build
# examples/consumer against that prefix, and run it.
add_test(NAME Package.ConsumerFindPackage
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DGENERATOR=${CMAKE_GENERATOR} -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
set_tests_properties(Package.ConsumerFindPackage PROPERTIES TIMEOUT 600)
