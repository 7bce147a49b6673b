add_library(sppnet_test_support STATIC vulkan_test.cpp)
target_link_libraries(sppnet_test_support PUBLIC sppnet_runtime GTest::gtest GTest::gtest_main)

# sppnet_gtest(<name> <sources…> LIBS <libs…> [TIMEOUT <seconds>]): a test binary whose tests run one by one
# under CTest, each with the validation layer on (and the given CTest timeout, when one is given).
function(sppnet_gtest name)
  cmake_parse_arguments(T "" "TIMEOUT" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE sppnet_test_support ${T_LIBS})
  set(props ENVIRONMENT "SPPNET_VALIDATION=1")
  if(T_TIMEOUT)
    list(APPEND props TIMEOUT ${T_TIMEOUT})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()
