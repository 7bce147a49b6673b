sppnet_gtest(test_runtime test_runtime.cpp)
sppnet_gtest(test_no_loader test_no_loader.cpp)
sppnet_gtest(test_device_memory test_device_memory.cpp)
