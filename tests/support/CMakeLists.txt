add_library(sppnet_test_support STATIC vulkan_test.cpp)
target_link_libraries(sppnet_test_support PUBLIC sppnet_runtime GTest::gtest GTest::gtest_main)

# sppnet_gtest(<name> <sources…> LIBS <libs…>): a test binary whose tests run one by one under CTest, each with
# the validation layer on.
function(sppnet_gtest name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE sppnet_test_support ${T_LIBS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "SPPNET_VALIDATION=1")
endfunction()
